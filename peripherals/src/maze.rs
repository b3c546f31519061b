//! Mazes: walls as segments, a start pose and a goal region, in a small
//! human-editable text format (documented with examples in
//! `peripherals/MAZES.md`).
//!
//! # Format
//!
//! One statement per line; `#` starts a comment; numbers are millimetres
//! (or degrees for the heading):
//!
//! ```text
//! size  W H                 # the maze's bounds: 0..W × 0..H
//! start X Y HEADING         # rear-axle midpoint; heading CCW from +x (90 = north)
//! goal  X1 Y1 X2 Y2         # rectangle; reached when the footprint centre is inside
//! wall  X1 Y1 X2 Y2         # one segment
//! path  X1 Y1 X2 Y2 ...     # a polyline: consecutive points joined by segments
//! box   X1 Y1 X2 Y2         # a rectangle outline (four segments)
//! expect goal               # the expected outcome (optional, once; default goal)
//! expect stop X1 Y1 X2 Y2   # ... or: the robot stops for good inside this rectangle
//! ```
//!
//! `size`, `start` and `goal` are required, once each. Errors carry the
//! 1-based line and column of the offending token.

use crate::world::{point_segment_distance, Footprint, Pose, Segment, Vec2};
use thiserror::Error;

/// A parsed maze.
#[derive(Clone, Debug, PartialEq)]
pub struct Maze {
    /// The name it was parsed under (file or built-in name), used in errors.
    pub name: String,
    /// Width (mm), x in `0..=width`.
    pub width: f64,
    /// Height (mm), y in `0..=height`.
    pub height: f64,
    /// Start pose of the rear-axle midpoint.
    pub start: Pose,
    /// Goal rectangle: min corner.
    pub goal_min: Vec2,
    /// Goal rectangle: max corner.
    pub goal_max: Vec2,
    /// Walls.
    pub walls: Vec<Segment>,
    /// What a correct robot does in this maze (`expect`; default
    /// [`Expect::Goal`]). Sweeps score runs against it.
    pub expect: Expect,
    start_pos: (usize, usize),
}

/// A maze's expected outcome (the `expect` statement).
#[derive(Clone, Debug, PartialEq)]
pub enum Expect {
    /// The robot reaches the goal rectangle (`expect goal`, the default).
    Goal,
    /// The robot stops for good (no drive step for the stall time) with
    /// its footprint centre inside `min..max` (`expect stop X1 Y1 X2 Y2`):
    /// a dead end, where the right answer is "no movement".
    Stop {
        /// Rectangle min corner.
        min: Vec2,
        /// Rectangle max corner.
        max: Vec2,
    },
}

impl Expect {
    /// `goal` or `stop`.
    pub fn name(&self) -> &'static str {
        match self {
            Expect::Goal => "goal",
            Expect::Stop { .. } => "stop",
        }
    }

    /// Whether `p` is inside the stop rectangle (`false` for `Goal`).
    pub fn in_stop_region(&self, p: Vec2) -> bool {
        match self {
            Expect::Goal => false,
            Expect::Stop { min, max } => {
                p.x >= min.x && p.x <= max.x && p.y >= min.y && p.y <= max.y
            }
        }
    }
}

/// A maze that does not parse or does not make sense.
#[derive(Debug, Error, PartialEq, Eq)]
#[error("{name}:{line}:{col}: {message}")]
pub struct MazeError {
    /// File or built-in name.
    pub name: String,
    /// 1-based line (0 = whole file).
    pub line: usize,
    /// 1-based column.
    pub col: usize,
    /// What is wrong.
    pub message: String,
}

impl Maze {
    /// Whether `p` lies in the goal rectangle.
    pub fn in_goal(&self, p: Vec2) -> bool {
        p.x >= self.goal_min.x
            && p.x <= self.goal_max.x
            && p.y >= self.goal_min.y
            && p.y <= self.goal_max.y
    }

    /// Read and parse a maze file (errors are labelled with its path; an
    /// unreadable file is reported at line 0).
    pub fn load(path: &std::path::Path) -> Result<Maze, MazeError> {
        let name = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| MazeError {
            name: name.clone(),
            line: 0,
            col: 0,
            message: e.to_string(),
        })?;
        Maze::parse(&name, &text)
    }

    /// Parse maze text; `name` labels errors.
    pub fn parse(name: &str, text: &str) -> Result<Maze, MazeError> {
        let mut p = Parser {
            name,
            size: None,
            start: None,
            goal: None,
            walls: Vec::new(),
            expect: None,
        };
        for (i, raw) in text.lines().enumerate() {
            p.line(i + 1, raw.split('#').next().unwrap_or(""))?;
        }
        p.finish(text.lines().count().max(1))
    }

    /// A picture of the maze on a grid of `cell_mm` cells, north up: `#`
    /// wall, `S` start, `G` goal, `.` free. Deterministic; for humans.
    pub fn to_ascii(&self, cell_mm: f64) -> String {
        let cols = (self.width / cell_mm).ceil() as usize + 1;
        let rows = (self.height / cell_mm).ceil() as usize + 1;
        let mut g = vec![vec!['.'; cols]; rows];
        let cell = |p: Vec2| {
            let c = ((p.x / cell_mm).floor() as usize).min(cols - 1);
            let r = ((p.y / cell_mm).floor() as usize).min(rows - 1);
            (r, c)
        };
        for (r, row) in g.iter_mut().enumerate() {
            for (c, ch) in row.iter_mut().enumerate() {
                let centre = Vec2::new((c as f64 + 0.5) * cell_mm, (r as f64 + 0.5) * cell_mm);
                if self.in_goal(centre) {
                    *ch = 'G';
                }
            }
        }
        for w in &self.walls {
            let len = libm::hypot(w.b.x - w.a.x, w.b.y - w.a.y);
            let n = (2.0 * len / cell_mm).ceil().max(1.0) as usize;
            for i in 0..=n {
                let t = i as f64 / n as f64;
                let (r, c) = cell(Vec2::new(
                    w.a.x + t * (w.b.x - w.a.x),
                    w.a.y + t * (w.b.y - w.a.y),
                ));
                g[r][c] = '#';
            }
        }
        let (r, c) = cell(Vec2::new(self.start.x, self.start.y));
        g[r][c] = 'S';
        let mut out = String::new();
        for row in g.iter().rev() {
            out.extend(row.iter());
            out.push('\n');
        }
        out
    }

    /// Check that a robot of `footprint` fits at the start: no wall crosses
    /// or lies inside its outline.
    pub fn check_start(&self, footprint: &Footprint) -> Result<(), MazeError> {
        for (k, w) in self.walls.iter().enumerate() {
            if footprint.hits(&self.start, w) {
                return Err(MazeError {
                    name: self.name.clone(),
                    line: self.start_pos.0,
                    col: self.start_pos.1,
                    message: format!("the robot at the start overlaps wall #{}", k + 1),
                });
            }
        }
        Ok(())
    }
}

static BUILTIN: [(&str, &str, &str); 5] = [
    ("m1", "the paper's environment: straight, left at a wall ahead and right, right at a wall ahead and left, goal", include_str!("mazes/m1.maze")),
    ("m2", "one straight corridor to the goal", include_str!("mazes/m2.maze")),
    ("m3", "dead end: walls ahead and on both sides, the network answers no movement", include_str!("mazes/m3.maze")),
    ("m4", "zig-zag: left, right, left, right", include_str!("mazes/m4.maze")),
    ("m5", "long course: six turns with long straights", include_str!("mazes/m5.maze")),
];

/// The built-in mazes: (name, one-line description, maze text).
pub fn builtin_mazes() -> &'static [(&'static str, &'static str, &'static str)] {
    &BUILTIN
}

/// Parse a built-in maze by name (`None` if there is no such maze).
pub fn builtin_maze(name: &str) -> Option<Result<Maze, MazeError>> {
    BUILTIN
        .iter()
        .find(|m| m.0 == name)
        .map(|m| Maze::parse(m.0, m.2))
}

/// A statement's place in the maze file: 1-based line and column.
type At = (usize, usize);

/// The maze text read so far: each statement with the place errors about
/// it name.
struct Parser<'a> {
    name: &'a str,
    size: Option<(f64, f64)>,
    /// The pose and the place of its first number.
    start: Option<(Pose, At)>,
    goal: Option<(Vec2, Vec2, At)>,
    /// Each wall with its statement's keyword place (`box` and `path` give
    /// several walls one place).
    walls: Vec<(Segment, At)>,
    /// `expect goal` (`None` rectangle) or `expect stop` with its rectangle,
    /// and the outcome word's place.
    expect: Option<(Option<(Vec2, Vec2)>, At)>,
}

/// One statement: its words with their 1-based columns, comment removed.
struct Statement<'t> {
    line: usize,
    toks: Vec<(usize, &'t str)>,
    /// The column just after the last word (where a missing one would go).
    end_col: usize,
}

impl<'t> Statement<'t> {
    /// The words of `body` (one line, comment removed), or `None` when the
    /// line is blank.
    fn new(line: usize, body: &'t str) -> Option<Statement<'t>> {
        let mut toks = Vec::new();
        let mut pos = 0;
        for t in body.split_whitespace() {
            let at = body[pos..].find(t).map(|o| o + pos).unwrap_or(pos);
            pos = at + t.len();
            toks.push((at + 1, t));
        }
        (!toks.is_empty()).then(|| Statement {
            line,
            toks,
            end_col: body.trim_end().len() + 1,
        })
    }

    fn keyword(&self) -> (usize, &'t str) {
        self.toks[0]
    }

    /// The words from `first` on as finite numbers.
    fn numbers(
        &self,
        first: usize,
        err: impl Fn(At, String) -> MazeError,
    ) -> Result<Vec<f64>, MazeError> {
        let mut nums = Vec::new();
        for &(c, t) in &self.toks[first..] {
            let v: f64 = t
                .parse()
                .map_err(|_| err((self.line, c), format!("`{t}` is not a number")))?;
            if !v.is_finite() {
                return Err(err((self.line, c), format!("`{t}` is not a finite number")));
            }
            nums.push(v);
        }
        Ok(nums)
    }

    /// The place of word `i`, or just after the last word when it is missing.
    fn at(&self, i: usize) -> At {
        (
            self.line,
            self.toks.get(i).map(|t| t.0).unwrap_or(self.end_col),
        )
    }
}

/// The rectangle with corners (x1, y1) and (x2, y2), as (min, max).
fn rect(n: &[f64]) -> (Vec2, Vec2) {
    (
        Vec2::new(n[0].min(n[2]), n[1].min(n[3])),
        Vec2::new(n[0].max(n[2]), n[1].max(n[3])),
    )
}

impl Parser<'_> {
    fn err(&self, (line, col): At, message: String) -> MazeError {
        MazeError {
            name: self.name.to_string(),
            line,
            col,
            message,
        }
    }

    /// Read one line (comment removed).
    fn line(&mut self, ln: usize, body: &str) -> Result<(), MazeError> {
        let Some(st) = Statement::new(ln, body) else {
            return Ok(());
        };
        let (kcol, kw) = st.keyword();
        let here = (ln, kcol);
        // `expect goal` / `expect stop X1 Y1 X2 Y2`: a word, then numbers.
        let first_num = if kw == "expect" { 2 } else { 1 };
        if kw == "expect" {
            if self.expect.is_some() {
                return Err(self.err(here, "second `expect`".into()));
            }
            let Some(&(wc, what)) = st.toks.get(1) else {
                return Err(self.err(
                    st.at(1),
                    "`expect` takes `goal` or `stop X1 Y1 X2 Y2`".into(),
                ));
            };
            if what != "goal" && what != "stop" {
                return Err(self.err((ln, wc), format!("`{what}` is not an outcome (goal, stop)")));
            }
        }
        let nums = st.numbers(first_num, |at, m| self.err(at, m))?;
        let need = |n: usize| {
            if nums.len() == n {
                Ok(())
            } else {
                Err(self.err(
                    st.at(n + first_num),
                    format!("`{kw}` takes {n} numbers, got {}", nums.len()),
                ))
            }
        };
        let dup = |seen: bool| {
            if seen {
                Err(self.err(here, format!("second `{kw}`")))
            } else {
                Ok(())
            }
        };
        match kw {
            "size" => {
                need(2)?;
                dup(self.size.is_some())?;
                if nums[0] <= 0.0 || nums[1] <= 0.0 {
                    return Err(self.err(st.at(1), "size must be positive".into()));
                }
                self.size = Some((nums[0], nums[1]));
            }
            "start" => {
                need(3)?;
                dup(self.start.is_some())?;
                self.start = Some((Pose::new_deg(nums[0], nums[1], nums[2]), st.at(1)));
            }
            "goal" => {
                need(4)?;
                dup(self.goal.is_some())?;
                let (a, b) = rect(&nums);
                self.goal = Some((a, b, st.at(1)));
            }
            "expect" => {
                let wc = st.at(1);
                if st.toks[1].1 == "goal" {
                    need(0)?;
                    self.expect = Some((None, wc));
                } else {
                    need(4)?;
                    self.expect = Some((Some(rect(&nums)), wc));
                }
            }
            "wall" => {
                need(4)?;
                self.walls
                    .push((Segment::new(nums[0], nums[1], nums[2], nums[3]), here));
            }
            "box" => {
                need(4)?;
                let (x1, y1, x2, y2) = (nums[0], nums[1], nums[2], nums[3]);
                for (xa, ya, xb, yb) in [
                    (x1, y1, x2, y1),
                    (x2, y1, x2, y2),
                    (x2, y2, x1, y2),
                    (x1, y2, x1, y1),
                ] {
                    self.walls.push((Segment::new(xa, ya, xb, yb), here));
                }
            }
            "path" => {
                if nums.len() < 4 || nums.len() % 2 != 0 {
                    let c = st.toks.last().map(|t| t.0).unwrap_or(kcol);
                    return Err(self.err(
                        (ln, c),
                        "`path` takes an even number (≥ 4) of numbers".into(),
                    ));
                }
                for w in nums.chunks(2).collect::<Vec<_>>().windows(2) {
                    self.walls
                        .push((Segment::new(w[0][0], w[0][1], w[1][0], w[1][1]), here));
                }
            }
            _ => {
                return Err(self.err(
                    here,
                    format!(
                        "unknown statement `{kw}` (size, start, goal, wall, path, box, expect)"
                    ),
                ))
            }
        }
        Ok(())
    }

    /// Check the whole maze (`end`: the last line, where a missing
    /// statement is reported) and build it.
    fn finish(self, end: usize) -> Result<Maze, MazeError> {
        let missing = |what: &str| self.err((end, 1), format!("missing `{what}`"));
        let (width, height) = self.size.ok_or_else(|| missing("size"))?;
        let (start, start_at) = self.start.ok_or_else(|| missing("start"))?;
        let (goal_min, goal_max, goal_at) = self.goal.ok_or_else(|| missing("goal"))?;
        let inside = |p: Vec2| p.x >= 0.0 && p.y >= 0.0 && p.x <= width && p.y <= height;
        let outside = |what: &str, at: At| {
            self.err(
                at,
                format!("{what} is outside the maze (0..{width} × 0..{height})"),
            )
        };
        if !inside(goal_min) || !inside(goal_max) {
            return Err(outside("goal", goal_at));
        }
        let start_xy = Vec2::new(start.x, start.y);
        if !inside(start_xy) {
            return Err(outside("start", start_at));
        }
        for (k, (w, at)) in self.walls.iter().enumerate() {
            if !inside(w.a) || !inside(w.b) {
                return Err(self.err(*at, format!("wall #{} leaves the maze bounds", k + 1)));
            }
            if point_segment_distance(start_xy, w) < 1.0 {
                return Err(self.err(start_at, format!("start is on wall #{}", k + 1)));
            }
        }
        let expect = match self.expect {
            Some((Some((min, max)), at)) => {
                if !inside(min) || !inside(max) {
                    return Err(outside("stop region", at));
                }
                Expect::Stop { min, max }
            }
            _ => Expect::Goal,
        };
        Ok(Maze {
            name: self.name.to_string(),
            width,
            height,
            start,
            goal_min,
            goal_max,
            walls: self.walls.into_iter().map(|(w, _)| w).collect(),
            expect,
            start_pos: start_at,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = "# test\nsize 1000 800\nstart 500 100 90\ngoal 400 600 600 700\nbox 0 0 1000 800\npath 300 0 300 500 700 500\nwall 10 10 20 20\n";

    #[test]
    fn parses_a_good_maze() {
        let m = Maze::parse("t", GOOD).unwrap();
        assert_eq!(m.walls.len(), 4 + 2 + 1);
        assert_eq!(m.walls[5], Segment::new(300.0, 500.0, 700.0, 500.0));
        assert!((m.start.heading_deg() - 90.0).abs() < 1e-12);
        assert!(m.in_goal(Vec2::new(500.0, 650.0)));
        assert!(!m.in_goal(Vec2::new(500.0, 750.0)));
    }

    fn e(text: &str) -> String {
        Maze::parse("t", text).unwrap_err().to_string()
    }

    #[test]
    fn errors_have_line_and_column() {
        assert_eq!(
            e("size 10 10\n  wal 1 2 3 4\n"),
            "t:2:3: unknown statement `wal` (size, start, goal, wall, path, box, expect)"
        );
        assert_eq!(e("size 10 1x0\n"), "t:1:9: `1x0` is not a number");
        assert_eq!(e("size 10\n"), "t:1:8: `size` takes 2 numbers, got 1");
        assert_eq!(e("size 10 10\nsize 10 10\n"), "t:2:1: second `size`");
        assert_eq!(e("size 100 100\nstart 5 5 0\n"), "t:2:1: missing `goal`");
        assert_eq!(
            e("size 100 100\nstart 5 5 0\ngoal 50 50 150 60\n"),
            "t:3:6: goal is outside the maze (0..100 × 0..100)"
        );
        assert_eq!(
            e("size 100 100\nstart 500 5 0\ngoal 50 50 60 60\n"),
            "t:2:7: start is outside the maze (0..100 × 0..100)"
        );
        assert_eq!(
            e("size 100 100\nstart 50 5 0\ngoal 50 50 60 60\nwall 50 0 50 100\n"),
            "t:2:7: start is on wall #1"
        );
        // A wall out of bounds names its own statement (`box` gives four
        // walls one place).
        assert_eq!(
            e("size 100 100\nstart 5 5 0\ngoal 50 50 60 60\nwall 1 1 2 2\n  box 10 10 20 120\n"),
            "t:5:3: wall #3 leaves the maze bounds"
        );
        assert_eq!(
            e("size 100 100\nstart 5 5 0\ngoal 50 50 60 60\nexpect stop 0 0 200 10\n"),
            "t:4:8: stop region is outside the maze (0..100 × 0..100)"
        );
        assert_eq!(
            e("size 100 100\npath 1 2 3\n"),
            "t:2:10: `path` takes an even number (≥ 4) of numbers"
        );
    }

    #[test]
    fn expect_statement() {
        assert_eq!(Maze::parse("t", GOOD).unwrap().expect, Expect::Goal);
        let m = Maze::parse("t", &format!("{GOOD}expect stop 600 700 400 600\n")).unwrap();
        assert_eq!(
            m.expect,
            Expect::Stop {
                min: Vec2::new(400.0, 600.0),
                max: Vec2::new(600.0, 700.0)
            }
        );
        assert!(m.expect.in_stop_region(Vec2::new(500.0, 650.0)));
        assert!(!m.expect.in_stop_region(Vec2::new(500.0, 750.0)));
        let g = Maze::parse("t", &format!("{GOOD}expect goal # comment\n")).unwrap();
        assert_eq!(g.expect.name(), "goal");
        assert_eq!(
            e(&format!("{GOOD}expect goal\nexpect goal\n")),
            "t:9:1: second `expect`"
        );
        assert_eq!(
            e(&format!("{GOOD}expect home\n")),
            "t:8:8: `home` is not an outcome (goal, stop)"
        );
        assert_eq!(
            e(&format!("{GOOD}expect stop 1 2 3\n")),
            "t:8:18: `expect` takes 4 numbers, got 3"
        );
        assert_eq!(
            e(&format!("{GOOD}expect goal 1\n")),
            "t:8:13: `expect` takes 0 numbers, got 1"
        );
        assert_eq!(
            e(&format!("{GOOD}expect\n")),
            "t:8:7: `expect` takes `goal` or `stop X1 Y1 X2 Y2`"
        );
        assert_eq!(
            e(&format!("{GOOD}expect stop 0 0 2000 10\n")),
            "t:8:8: stop region is outside the maze (0..1000 × 0..800)"
        );
    }

    #[test]
    fn start_overlapping_a_wall_is_reported() {
        let m = Maze::parse(
            "t",
            "size 1000 1000\nstart 500 500 90\ngoal 0 0 10 10\nwall 450 560 550 560\n",
        )
        .unwrap();
        let fp = Footprint {
            length: 150.0,
            width: 110.0,
            rear_overhang: 25.0,
        };
        assert_eq!(
            m.check_start(&fp).unwrap_err().to_string(),
            "t:2:7: the robot at the start overlaps wall #1"
        );
    }

    #[test]
    fn ascii_picture() {
        let m = Maze::parse(
            "t",
            "size 400 400\nstart 150 150 90\ngoal 260 260 350 350\nbox 0 0 400 400\n",
        )
        .unwrap();
        assert_eq!(m.to_ascii(100.0), "#####\n#..G#\n#...#\n#S..#\n#####\n");
    }

    #[test]
    fn load_reports_missing_files() {
        let e = Maze::load(std::path::Path::new("/nonexistent/x.maze")).unwrap_err();
        assert_eq!((e.name.as_str(), e.line), ("/nonexistent/x.maze", 0));
    }

    #[test]
    fn builtins_parse_and_fit() {
        let fp = crate::board::Board::default().robot.footprint;
        assert!(builtin_mazes().len() >= 5);
        for (name, desc, _) in builtin_mazes() {
            let m = builtin_maze(name).unwrap().unwrap();
            m.check_start(&fp).unwrap();
            assert!(!desc.is_empty());
        }
        assert!(builtin_maze("nope").is_none());
    }
}
