//! `picsim paper`: the tests of the paper's section 5 (Tripathi & Rihani,
//! "Motion planning of an autonomous mobile robot using artificial neural
//! network") on the emulated robot, each printed next to what the paper
//! reports, with a verdict (`agrees` / `differs`).
//!
//! | section | what runs | the paper's figure |
//! |---|---|---|
//! | 5.1 | m1, built-in firmware, the first straight move: drive steps and the distance the world moved | 7 × 50 × 4 = 1,400 steps for 6 in |
//! | 5.2 | the firmware's 0° reading (`rd_x3`, through the chip's ADC) with the typical sensor unit facing a wall at 50–800 mm; per 6-inch slot the largest departure from the straight line through the slot's ends; Figure 5.1 as SVG (`--svg`) | a graph (no numbers), linear per 6-inch slot, th = 95 |
//! | 5.3 | m1: the servo's targets and arrivals during the first scan, up to its report | 0, −45, −90, 0, +45, +90, back to 0 |
//! | 5.4 | m1 with the built-in firmware (±60° steering) and with ±45° steering (the drive steps of a 90° turn recomputed for 45°) | ±45° comes close to the wall (collides); ±60° clears |
//! | 5.5 | the 14 rows of Table 4.1: the float network's three outputs, its decision at 0.8, the fixed-point model's, and the firmware's first UART line on the robot board with the sensor near (2.4 V) where the row has a 1 | Table 4.1's outputs, 0.8 threshold |
//! | 5.6 | m1, the built-in firmware, the default board | "performed well" |
//!
//! Contract: the report is a pure function of the sources (no seed, no
//! clock: the default board has no noise and no jitter), so two runs print
//! the same bytes. It is a report: exit 0 whatever the verdicts (the last
//! line counts them), 2 on an error.

use std::fmt::Write as _;
use std::process::ExitCode;
use std::sync::Arc;

use picsim_emulator::image::Image;

use picsim_firmware_asm::ann::{self, Decision};
use picsim_firmware_asm::asm::{self, AsmOptions};
use picsim_firmware_asm::firmware::{self, RobotBench, SensorFn};
use picsim_firmware_asm::variant;
use picsim_peripherals::sharp::{adc8, typical_voltage};
use picsim_peripherals::{builtin_maze, Board, EventKind, Outcome, Simulation, Summary};

use crate::chip::McuChip;
use crate::error::CliError;
use crate::out::out;
use crate::output::Sink;

/// Arguments of `picsim paper`.
#[derive(clap::Args, Debug)]
pub struct PaperArgs {
    /// Also write Figure 5.1 (the 0° reading against distance, the 6-inch
    /// slots and th) as SVG to FILE or `-`.
    #[arg(long, value_name = "FILE|-")]
    pub svg: Option<String>,
}

/// The paper's threshold th on the 8-bit reading (5.5).
pub const TH: u8 = 95;
/// Six inches in mm (5.1's slot).
pub const SLOT_MM: f64 = 152.4;
/// The distances of 5.2's sweep (mm): 50 to 800 in steps of 25, and the
/// 6-inch slot ends.
pub fn distances() -> Vec<f64> {
    let mut d: Vec<f64> = (2..=32).map(|k| 25.0 * f64::from(k)).collect();
    d.extend((1..=5).map(|k| SLOT_MM * f64::from(k)));
    d.sort_by(f64::total_cmp);
    d.dedup();
    d
}

/// Run `picsim paper`.
pub fn run(a: &PaperArgs) -> Result<ExitCode, CliError> {
    let mut sink = a
        .svg
        .as_ref()
        .map(|s| Sink::open(s).map(|k| (s.clone(), k)))
        .transpose()
        .map_err(|e| CliError::write(a.svg.as_deref().unwrap_or("-"), e))?;
    let r = report()?;
    if let Some((spec, mut k)) = sink.take() {
        std::io::Write::write_all(&mut k, fig51_svg(&r.fig51).as_bytes())
            .map_err(|e| CliError::write(&spec, e))?;
        k.commit().map_err(|e| CliError::write(&spec, e))?;
    }
    out!("{}", r.text)?;
    Ok(ExitCode::SUCCESS)
}

/// The report's text and Figure 5.1's points.
#[derive(Debug)]
pub struct Report {
    /// What `picsim paper` prints.
    pub text: String,
    /// (distance mm, 8-bit reading) of 5.2.
    pub fig51: Vec<(f64, u8)>,
}

/// The sections that agree and those that differ.
#[derive(Debug, Default)]
struct Tally {
    agree: Vec<&'static str>,
    differ: Vec<&'static str>,
}

fn verdict(ok: bool, t: &mut Tally, section: &'static str) -> &'static str {
    if ok {
        t.agree.push(section);
        "agrees"
    } else {
        t.differ.push(section);
        "differs"
    }
}

fn built_in() -> Result<Image, CliError> {
    firmware::build_default()
        .map(|b| b.image)
        .map_err(CliError::from)
}

/// A maze run of `image` in the built-in maze `maze` on the default board,
/// events recorded; also stepping until `until` says stop (then the
/// summary is of that moment).
fn maze_run(
    image: &Image,
    maze: &str,
    until: impl Fn(&Simulation<McuChip>) -> bool,
) -> Result<(Summary, Simulation<McuChip>), CliError> {
    let board = Board::default();
    let m = builtin_maze(maze).expect("a built-in maze")?;
    let mcu = crate::world::board_mcu(image, &board);
    let mut sim = Simulation::new(McuChip::new(mcu), board, m, 0)?;
    loop {
        let ended = sim
            .events()
            .last()
            .is_some_and(|e| matches!(e.kind, EventKind::Outcome { .. }));
        if ended || until(&sim) {
            break;
        }
        sim.step();
    }
    Ok((sim.summary(), sim))
}

/// The firmware's 0° reading (`rd_x3`) of its first scan with `volts` at
/// every angle.
fn reading_at(image: &Image, volts: f64) -> Result<u8, CliError> {
    let addr = image
        .symbol("rd_x3")
        .map(|s| s.value as u16)
        .ok_or_else(|| CliError::Input("built-in firmware: no symbol rd_x3".into()))?;
    let f: SensorFn = Arc::new(move |_| volts);
    let mut b = RobotBench::new(image, f);
    let cps = b.cycles_per_second();
    let lines = b.run_lines(1, (5.0 * cps) as u64);
    if lines.is_empty() {
        return Err(CliError::Input(
            "built-in firmware: no report within 5 s".into(),
        ));
    }
    Ok(b.mcu().peek(addr))
}

/// The sensor for a Table 4.1 row: near (2.4 V) at the scan angles whose
/// bit is 1 (bit 4 = X1 = −90° … bit 0 = X5 = +90°), far (0.5 V) elsewhere.
fn sensor_for(pattern: u8) -> SensorFn {
    Arc::new(move |deg: f64| {
        let bit = match deg.round() as i32 {
            -90 => 4,
            -45 => 3,
            0 => 2,
            45 => 1,
            90 => 0,
            _ => return 0.5,
        };
        if pattern >> bit & 1 == 1 {
            2.4
        } else {
            0.5
        }
    })
}

/// Drive steps of a 90° turn at `steer_deg` of steering: the rear axle's
/// arc R·π/2 with R = wheelbase / tan(steer), over the mm per drive step.
pub fn turn_steps(board: &Board, steer_steps: u32) -> u32 {
    let deg = f64::from(steer_steps) / board.steer.steps_per_degree();
    let r = board.robot.wheelbase_mm / deg.to_radians().tan();
    (r * std::f64::consts::FRAC_PI_2 / board.drive.mm_per_step()).round() as u32
}

/// The built-in firmware with the steering turned `steer_steps` for a turn
/// and the turn's drive steps recomputed ([`turn_steps`]).
fn steering_variant(steer_steps: u32, turn: u32) -> Result<Image, CliError> {
    let mut src = variant::variant_source(&variant::paper(TH))
        .map_err(|e| CliError::Input(format!("built-in firmware: {e}")))?;
    for (anchor, with) in [
        (
            "STEER_STEPS     equ     .341 ",
            format!("STEER_STEPS     equ     .{steer_steps} "),
        ),
        (
            "TURN_STEPS      equ     .835 ",
            format!("TURN_STEPS      equ     .{turn} "),
        ),
    ] {
        if !src.contains(anchor) {
            return Err(CliError::Input(format!(
                "built-in firmware: no line `{}` to patch",
                anchor.trim()
            )));
        }
        src = src.replacen(anchor, &with, 1);
    }
    asm::assemble_str("robot.asm", &src, &AsmOptions::default())
        .map(|a| a.image)
        .map_err(|e| CliError::Input(format!("steering variant: {e}")))
}

fn seconds(board: &Board, cycle: u64) -> f64 {
    cycle as f64 / board.cycles_per_second()
}

/// What the sections write to: the report text and the tally of verdicts.
struct Sheet {
    s: String,
    tally: Tally,
}

/// 5.1: the first straight move of m1 in drive steps and millimetres.
fn section_5_1(board: &Board, image: &Image, sh: &mut Sheet) -> Result<(), CliError> {
    let Sheet { s, tally } = sh;
    let (at2, _) = maze_run(image, "m1", |sim| sim.uart_lines().len() >= 2)?;
    let steps = at2.drive_steps;
    let mm = at2.distance_mm;
    let ok = steps == 1400.0 && (mm - SLOT_MM).abs() < 0.05;
    let _ = writeln!(
        s,
        "5.1 forward motion\n  paper:  7 x 50 x 4 = 1400 steps move the vehicle 6 in (152.4 mm)\n  \
         picsim: the first straight move of m1 is {steps:.0} drive steps, the world moved {mm:.2} mm \
         ({:.6} mm/step: the board's travel_steps/travel_mm are this calibration)\n  {}\n",
        board.drive.mm_per_step(),
        verdict(ok, tally, "5.1")
    );
    Ok(())
}

/// 5.2: the 0° reading against the distance (Figure 5.1) and how straight
/// it is within each 6-inch slot; the figure's points.
fn section_5_2(board: &Board, image: &Image, sh: &mut Sheet) -> Result<Vec<(f64, u8)>, CliError> {
    let Sheet { s, tally } = sh;
    let mut fig = Vec::new();
    for d in distances() {
        fig.push((d, reading_at(image, typical_voltage(Some(d)))?));
    }
    let near_model = (1..=2000)
        .map(f64::from)
        .find(|&d| adc8(typical_voltage(Some(d)), board.supply_v) >= TH);
    let far_model = (1..=2000)
        .rev()
        .map(f64::from)
        .find(|&d| adc8(typical_voltage(Some(d)), board.supply_v) >= TH);
    let _ = writeln!(
        s,
        "5.2 sensor calibration (Figure 5.1: the 0° reading, ADRESH, against the distance to a wall)\n  \
         paper:  a graph only (no numbers); linear within each 6-inch slot; th = {TH}\n  picsim:"
    );
    let mut line = String::from("   ");
    for (k, (d, v)) in fig.iter().enumerate() {
        let _ = write!(line, " {:.0}mm={v}", d);
        if k % 8 == 7 {
            let _ = writeln!(s, "{line}");
            line = String::from("   ");
        }
    }
    if !line.trim().is_empty() {
        let _ = writeln!(s, "{line}");
    }
    let mut slots = Vec::new();
    for k in 0..5u32 {
        let (lo, hi) = (SLOT_MM * f64::from(k), SLOT_MM * f64::from(k + 1));
        let pts: Vec<&(f64, u8)> = fig
            .iter()
            .filter(|(d, _)| *d >= lo - 1e-9 && *d <= hi + 1e-9)
            .collect();
        let (Some(a), Some(b)) = (pts.first(), pts.last()) else {
            continue;
        };
        let dev = pts
            .iter()
            .map(|(d, v)| {
                let line = f64::from(a.1)
                    + (f64::from(b.1) - f64::from(a.1)) * (d - a.0) / (b.0 - a.0).max(1e-9);
                (f64::from(*v) - line).abs()
            })
            .fold(0.0, f64::max);
        let _ = writeln!(
            s,
            "    slot {}-{} in ({:.0}-{:.0} mm measured): {} -> {}, largest departure from the straight line {dev:.1} counts",
            6 * k,
            6 * (k + 1),
            a.0,
            b.0,
            a.1,
            b.1
        );
        slots.push(dev);
    }
    let linear = slots.iter().filter(|&&d| d <= 2.0).count();
    let _ = writeln!(
        s,
        "    th = {TH}: a wall between {:.0} and {:.0} mm along the beam reads >= th (sensor model, typical unit)\n  {} \
         ({linear} of {} slots straight within 2 counts, the ADC's 1-count step and one for the curve; \
         the sensor model follows the datasheet's curve, whose peak is at 7 cm)\n",
        near_model.unwrap_or(0.0),
        far_model.unwrap_or(0.0),
        verdict(linear == slots.len() && !slots.is_empty(), tally, "5.2"),
        slots.len()
    );
    Ok(fig)
}

/// 5.3: the servo's targets and arrivals during the first scan of m1.
fn section_5_3(board: &Board, image: &Image, sh: &mut Sheet) -> Result<(), CliError> {
    let Sheet { s, tally } = sh;
    let (_, sim) = maze_run(image, "m1", |sim| !sim.uart_lines().is_empty())?;
    let mut targets: Vec<(u64, f64)> = Vec::new();
    let mut arrivals: Vec<(u64, f64)> = Vec::new();
    let mut report_at = 0;
    for e in sim.events() {
        match &e.kind {
            EventKind::ServoPulse { target_deg, .. } => targets.push((e.cycle, *target_deg)),
            EventKind::ServoArrived { angle_deg } => arrivals.push((e.cycle, *angle_deg)),
            EventKind::UartLine { .. } if report_at == 0 => report_at = e.cycle,
            _ => {}
        }
    }
    let mut order: Vec<f64> = vec![0.0];
    for t in &targets {
        if order.last() != Some(&t.1) {
            order.push(t.1);
        }
    }
    let want = [0.0, -45.0, -90.0, 0.0, 45.0, 90.0, 0.0];
    let ms = |c: u64| seconds(board, c) * 1e3;
    let start = targets.iter().find(|t| t.1 != 0.0).map_or(0, |t| t.0);
    let _ = writeln!(
        s,
        "5.3 scan sequence (the first scan of m1; times in ms since power-up)\n  \
         paper:  0, -45, -90, 0 (a +90 move), +45, +90, back to 0 (a -90 move); each reading shown on the LCD\n  \
         picsim: servo targets {}\n          new target seen:{}\n          arrived:{}\n          \
         report (UART line) at {:.1} ms: {:.1} ms from the first move\n  {}\n",
        order
            .iter()
            .map(|a| format!("{a:+.0}"))
            .collect::<Vec<_>>()
            .join(", "),
        targets
            .iter()
            .map(|(c, a)| format!(" {a:+.0}@{:.1}", ms(*c)))
            .collect::<String>(),
        arrivals
            .iter()
            .map(|(c, a)| format!(" {a:+.0}@{:.1}", ms(*c)))
            .collect::<String>(),
        ms(report_at),
        ms(report_at.saturating_sub(start)),
        verdict(order == want, tally, "5.3")
    );
    Ok(())
}

/// 5.4: m1 with ±60° steering and with ±45°; the ±60° run and its
/// simulation, which 5.6 reports.
fn section_5_4(
    board: &Board,
    image: &Image,
    sh: &mut Sheet,
) -> Result<(Summary, Simulation<McuChip>), CliError> {
    let Sheet { s, tally } = sh;
    let steer60 = (60.0 * board.steer.steps_per_degree()).round() as u32;
    let steer45 = (45.0 * board.steer.steps_per_degree()).round() as u32;
    let (t60, t45) = (turn_steps(board, steer60), turn_steps(board, steer45));
    let img45 = steering_variant(steer45, t45)?;
    let (r60, sim60) = maze_run(image, "m1", |_| false)?;
    let (r45, _) = maze_run(&img45, "m1", |_| false)?;
    let collides = |o: &Outcome| matches!(o, Outcome::Collision { .. });
    let _ = writeln!(
        s,
        "5.4 left and right turns (m1: one left and one right turn)\n  paper:  at -45/+45 the curve is long and the body comes close to the wall; -60/+60 avoids the collision\n  \
         picsim: +-60 deg ({steer60} steering steps, {t60} drive steps per 90 deg turn; the firmware has 835): {} after {} left, {} right turns\n          \
         +-45 deg ({steer45} steering steps, {t45} drive steps): {} after {} left, {} right turns\n  {}\n",
        r60.outcome,
        r60.turns_left,
        r60.turns_right,
        r45.outcome,
        r45.turns_left,
        r45.turns_right,
        verdict(
            r60.outcome == Outcome::GoalReached && collides(&r45.outcome) && t60 == 835,
            tally,
            "5.4"
        )
    );
    Ok((r60, sim60))
}

/// 5.5: Table 4.1 through the float network, the fixed-point one and the
/// firmware.
fn section_5_5(image: &Image, sh: &mut Sheet) -> Result<(), CliError> {
    let Sheet { s, tally } = sh;
    let net = ann::parse_weights(firmware::DEFAULT_WEIGHTS)
        .map_err(|e| CliError::Input(format!("committed weights: {e}")))?;
    let fixed = ann::quantize(&net).map_err(|e| CliError::Input(format!("quantize: {e}")))?;
    let rows = ann::table41();
    let _ = writeln!(
        s,
        "5.5 Table 4.1 through the network (threshold 0.8 on tanh outputs) and the firmware (th = {TH})\n  \
         X1X2X3X4X5  paper         straight    left   right  float  fixed  firmware"
    );
    let mut agree = [0usize; 3];
    for r in &rows {
        let o = net.outputs(r.pattern);
        let fl = ann::decide_by(o, ann::THRESHOLD);
        let fx = fixed.decide(r.pattern);
        let mut b = RobotBench::new(image, sensor_for(r.pattern));
        let cps = b.cycles_per_second();
        let line = b
            .run_lines(1, (5.0 * cps) as u64)
            .first()
            .map(|l| l.trim_end().to_string())
            .unwrap_or_default();
        let fw = line.chars().last().unwrap_or('?');
        for (k, got) in [fl.letter(), fx.letter(), fw].iter().enumerate() {
            agree[k] += usize::from(*got == r.target.letter());
        }
        let name = match r.target {
            Decision::Straight => "straight",
            Decision::Left => "left",
            Decision::Right => "right",
            Decision::NoMovement => "no movement",
        };
        let _ = writeln!(
            s,
            "  {:05b}       {name:<12} {:>8.3} {:>7.3} {:>7.3}  {:>5}  {:>5}  {:>8}",
            r.pattern,
            o[0],
            o[1],
            o[2],
            fl.letter(),
            fx.letter(),
            line
        );
    }
    let n = rows.len();
    let _ = writeln!(
        s,
        "  (S straight, L left, R right, X no movement: no output above 0.8)\n  \
         paper: 14/14 rows as listed; picsim: float {}/{n}, fixed point {}/{n}, firmware {}/{n}\n  {}\n",
        agree[0],
        agree[1],
        agree[2],
        verdict(agree == [n, n, n] && n == 14, tally, "5.5")
    );
    Ok(())
}

/// 5.6: the autonomous run of m1 (the ±60° run of 5.4).
fn section_5_6(r60: &Summary, sim60: &Simulation<McuChip>, sh: &mut Sheet) {
    let Sheet { s, tally } = sh;
    let letters: String = sim60
        .uart_lines()
        .iter()
        .filter_map(|l| l.trim_end().chars().last())
        .collect();
    let _ = writeln!(
        s,
        "5.6 autonomous run (m1, the paper's environment of Figure 4.1)\n  paper:  the ANN performed well, as in the simulation of Table 4.1\n  \
         picsim: {} in {:.1} s, {} decisions ({} left, {} right turns: {}), {:.0} mm driven\n  {}",
        r60.outcome,
        r60.seconds,
        r60.uart_lines,
        r60.turns_left,
        r60.turns_right,
        letters,
        r60.distance_mm,
        verdict(r60.outcome == Outcome::GoalReached, tally, "5.6")
    );
}

/// Run every test and build the report.
pub fn report() -> Result<Report, CliError> {
    let board = Board::default();
    let image = built_in()?;
    let mut sh = Sheet {
        s: String::new(),
        tally: Tally::default(),
    };
    let _ = writeln!(
        sh.s,
        "picsim paper: the tests of the paper's section 5 on the emulated robot\n\
         (built-in firmware, default board: typical sensor unit, no noise, no jitter)\n"
    );
    section_5_1(&board, &image, &mut sh)?;
    let fig = section_5_2(&board, &image, &mut sh)?;
    section_5_3(&board, &image, &mut sh)?;
    let (r60, sim60) = section_5_4(&board, &image, &mut sh)?;
    section_5_5(&image, &mut sh)?;
    section_5_6(&r60, &sim60, &mut sh);
    let Sheet { mut s, tally } = sh;
    let _ = writeln!(
        s,
        "\nsummary: {} of {} sections agree with the paper{}",
        tally.agree.len(),
        tally.agree.len() + tally.differ.len(),
        if tally.differ.is_empty() {
            String::new()
        } else {
            format!(" (differs: {})", tally.differ.join(", "))
        }
    );
    Ok(Report {
        text: s,
        fig51: fig,
    })
}

/// Figure 5.1 as SVG: the reading (0–255) against the distance (0–80 cm),
/// the 6-inch slot boundaries (dashed) and th (red). Numbers with one
/// decimal: the same points give the same bytes.
pub fn fig51_svg(points: &[(f64, u8)]) -> String {
    let (w, h, l, b) = (640.0, 400.0, 60.0, 50.0);
    let (pw, ph) = (w - l - 20.0, h - b - 30.0);
    let x = |mm: f64| l + mm / 800.0 * pw;
    let y = |v: f64| 30.0 + ph - v / 255.0 * ph;
    let mut s = crate::svg_out::plot_open(w, h);
    let _ = writeln!(
        s,
        r##"<text x="{l:.1}" y="18.0" font-size="14">Figure 5.1 (picsim): 0° reading (ADRESH) against the distance to the wall</text>"##
    );
    let _ = writeln!(
        s,
        r##"<g stroke="#000000" stroke-width="1"><line x1="{l:.1}" y1="{:.1}" x2="{:.1}" y2="{:.1}"/><line x1="{l:.1}" y1="30.0" x2="{l:.1}" y2="{:.1}"/></g>"##,
        30.0 + ph,
        l + pw,
        30.0 + ph,
        30.0 + ph
    );
    for cm in (0..=80).step_by(10) {
        let xx = x(f64::from(cm) * 10.0);
        let _ = writeln!(
            s,
            r#"<text x="{xx:.1}" y="{:.1}" text-anchor="middle">{cm}</text>"#,
            30.0 + ph + 16.0
        );
    }
    let _ = writeln!(
        s,
        r#"<text x="{:.1}" y="{:.1}" text-anchor="middle">distance (cm); dashed: 6-inch slots</text>"#,
        l + pw / 2.0,
        h - 8.0
    );
    for v in (0..=250).step_by(50) {
        let yy = y(f64::from(v));
        let _ = writeln!(
            s,
            r#"<text x="{:.1}" y="{:.1}" text-anchor="end">{v}</text>"#,
            l - 6.0,
            yy + 4.0
        );
    }
    let _ = writeln!(
        s,
        r##"<g stroke="#808080" stroke-dasharray="4 4">{}</g>"##,
        (1..=5)
            .map(|k| {
                let xx = x(SLOT_MM * f64::from(k));
                format!(
                    r#"<line x1="{xx:.1}" y1="30.0" x2="{xx:.1}" y2="{:.1}"/>"#,
                    30.0 + ph
                )
            })
            .collect::<String>()
    );
    let ty = y(f64::from(TH));
    let _ = writeln!(
        s,
        r##"<line x1="{l:.1}" y1="{ty:.1}" x2="{:.1}" y2="{ty:.1}" stroke="#e00000"/><text x="{:.1}" y="{:.1}" fill="#e00000" text-anchor="end">th = {TH}</text>"##,
        l + pw,
        l + pw,
        ty - 4.0
    );
    let pts: Vec<String> = points
        .iter()
        .map(|(d, v)| format!("{:.1},{:.1}", x(*d), y(f64::from(*v))))
        .collect();
    let _ = writeln!(
        s,
        r##"<polyline points="{}" fill="none" stroke="#0050ff" stroke-width="2"/>"##,
        pts.join(" ")
    );
    for p in &pts {
        let (cx, cy) = p.split_once(',').unwrap_or(("0", "0"));
        let _ = writeln!(s, r##"<circle cx="{cx}" cy="{cy}" r="3" fill="#0050ff"/>"##);
    }
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn turn_steps_of_the_firmware() {
        let b = Board::default();
        // 341 steering steps (59.94°) give the firmware's 835.
        assert_eq!(turn_steps(&b, 341), 835);
        // 45° exactly: R = wheelbase = 100 mm, arc 157.08 mm.
        assert_eq!(turn_steps(&b, 256), 1443);
    }

    #[test]
    fn distances_hold_the_slot_ends() {
        let d = distances();
        assert_eq!(d.first(), Some(&50.0));
        assert_eq!(d.last(), Some(&800.0));
        for k in 1..=5 {
            assert!(d.contains(&(SLOT_MM * f64::from(k))));
        }
    }

    #[test]
    fn figure_is_deterministic_text() {
        let a = fig51_svg(&[(100.0, 120), (200.0, 60)]);
        assert_eq!(a, fig51_svg(&[(100.0, 120), (200.0, 60)]));
        assert!(a.starts_with("<svg "));
        assert!(a.contains(">th = 95</text>"));
        assert_eq!(a.matches("<circle").count(), 2);
    }
}
