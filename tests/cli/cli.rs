//! The command line as a newcomer meets it (#22): outputs, summaries and
//! documents that are not errors. (Bad input is in tests/cli/errors.rs.) Each
//! test runs the built binary, or `$PICSIM_TEST_BIN`.

use crate::common::{picsim, picsim_out, Scratch};

/// The root of the repository.
fn root() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// #22 point 9: a budget of figures read from the image alone fits any
/// firmware; no run of the robot's routines is needed.
#[test]
fn budget_of_static_figures_fits_any_firmware() {
    let s = Scratch::new(
        "cli_budget_static",
        &[
            ("p.asm", b"    org 0\nstart:\n    goto start\n    end\n"),
            ("p.budget", b"program_words = 10\nstack_static = 8\n"),
        ],
    );
    let (code, err) = picsim(&s.dir, &["asm", "p.asm", "--elf"]);
    assert_eq!(code, 0, "{err}");
    for fw in ["p.elf", "p.hex"] {
        let (code, out, err) = picsim_out(&s.dir, &["budget", fw, "--budget", "p.budget"]);
        assert_eq!(code, 0, "{fw}: {err}");
        let lines: Vec<&str> = out.lines().collect();
        assert_eq!(lines.len(), 2, "{out}");
        assert!(
            lines[0].starts_with("program_words") && lines[0].ends_with("ok"),
            "{out}"
        );
        assert!(
            lines[1].starts_with("stack_static") && lines[1].ends_with("ok"),
            "{out}"
        );
    }
}

/// The records of an event trace (without the `#` header).
fn records(t: &str) -> Vec<&str> {
    t.lines().filter(|l| !l.starts_with('#')).collect()
}

/// #22 point 10: `run --noise MV` makes `--seed` matter, and --help says
/// that it matters only with noise or jitter.
#[test]
fn run_noise_makes_the_seed_matter() {
    let s = Scratch::new("cli_noise", &[]);
    let trace = |seed: &str, noise: Option<&str>| {
        let mut args = vec![
            "run",
            "--maze",
            "m1",
            "--max-time",
            "1",
            "--seed",
            seed,
            "--trace",
            "-",
        ];
        if let Some(n) = noise {
            args.extend_from_slice(&["--noise", n]);
        }
        let (code, out, err) = picsim_out(&s.dir, &args);
        assert!(code == 0 || code == 1, "{args:?}: {err}");
        out
    };
    let (a, b) = (trace("1", Some("20")), trace("2", Some("20")));
    assert!(records(&a).len() > 10, "{a}");
    assert_ne!(
        records(&a),
        records(&b),
        "--noise 20: seeds 1 and 2 gave the same run"
    );
    // Without noise (the default board) the seed changes nothing.
    assert_eq!(records(&trace("1", None)), records(&trace("2", None)));
    let (_, help, _) = picsim_out(&s.dir, &["run", "--help"]);
    assert!(help.contains("--noise <MV>"), "{help}");
    assert!(help.contains("changes nothing when both are 0"), "{help}");
}

/// The `fnv64=` value of a line.
fn fnv(line: &str) -> &str {
    let i = line.find("fnv64=").expect("fnv64=") + 6;
    let t = &line[i..];
    t.split(|c: char| !c.is_ascii_alphanumeric())
        .next()
        .unwrap()
}

/// #22 point 11: one firmware, one fingerprint, in the sweep JSON and in
/// the event trace header.
#[test]
fn sweep_and_event_trace_give_one_fingerprint() {
    let s = Scratch::new("cli_fingerprint", &[]);
    let (code, json, err) = picsim_out(
        &s.dir,
        &[
            "sweep",
            "--mazes",
            "m1",
            "--seeds",
            "0..1",
            "--max-time",
            "0.5",
            "--json",
        ],
    );
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&json).expect("JSON");
    let swept = v
        .pointer("/config/firmware_fnv64")
        .and_then(|x| x.as_str())
        .unwrap_or_else(|| panic!("no config.firmware_fnv64 in {json:.400}"))
        .to_string();
    let (_, trace, err) = picsim_out(
        &s.dir,
        &["run", "--maze", "m1", "--max-time", "0.5", "--trace", "-"],
    );
    let header = trace
        .lines()
        .find(|l| l.starts_with("# firmware:"))
        .unwrap_or_else(|| panic!("{err}"));
    assert_eq!(fnv(header), swept);
}

/// The text of the last `<text>` element with `font-size="SIZE"`.
fn svg_text<'a>(svg: &'a str, size: &str) -> &'a str {
    let tag = format!("font-size=\"{size}\"");
    // The legend is written last.
    let i = svg.rfind(&tag).expect("text element");
    let t = &svg[i..];
    let a = t.find('>').unwrap() + 1;
    let b = t.find("</text>").unwrap();
    &t[a..b]
}

/// #22 point 12: the SVG caption fits the picture and gives the run's
/// time, as the summary does.
#[test]
fn svg_caption_fits_and_gives_the_summary_time() {
    let s = Scratch::new("cli_svg_m3", &[]);
    let (code, out, err) = picsim_out(&s.dir, &["run", "--maze", "m3", "--svg", "m3.svg"]);
    assert!(code == 0 || code == 1, "{err}");
    let svg = std::fs::read_to_string(s.path("m3.svg")).unwrap();
    assert!(svg.contains("<!-- picsim="), "the SVG names its build");
    let width: f64 = svg
        .split("width=\"")
        .nth(1)
        .and_then(|t| t.split('"').next())
        .and_then(|t| t.parse().ok())
        .expect("svg width");
    // A sans-serif character is about 0.55 em on average.
    for size in ["14", "12"] {
        let text = svg_text(&svg, size);
        let need = text.chars().count() as f64 * size.parse::<f64>().unwrap() * 0.55;
        assert!(width >= need, "width {width} < {need} for '{text}'");
    }
    let time: f64 = out
        .lines()
        .find_map(|l| l.strip_prefix("time:"))
        .and_then(|t| t.split_whitespace().next())
        .and_then(|t| t.parse().ok())
        .unwrap_or_else(|| panic!("no time in {out}"));
    let caption = svg_text(&svg, "14");
    assert!(
        caption.contains(&format!("{time:.3} s")),
        "{caption} vs {time}"
    );
}

/// #22 point 15: the console summary says how many lines it shows, and
/// the VCD's sensor pin is a real signal of its voltage.
#[test]
fn console_summary_and_vcd_sensor_pin() {
    let s = Scratch::new("cli_console_vcd", &[]);
    let (code, out, err) = picsim_out(&s.dir, &["run", "--maze", "m1", "--vcd", "m1.vcd"]);
    assert_eq!(code, 0, "{err}");
    let console = out
        .lines()
        .find(|l| l.starts_with("console:"))
        .unwrap_or_else(|| panic!("{out}"));
    assert_eq!(
        console,
        "console:   14 lines, 0 framing errors (the last 5 shown)"
    );
    let vcd_text = std::fs::read_to_string(s.path("m1.vcd")).unwrap();
    assert!(vcd_text.contains("picsim="), "the VCD names its build");
    let f = std::io::BufReader::new(std::fs::File::open(s.path("m1.vcd")).unwrap());
    let mut p = vcd::Parser::new(f);
    let h = p.parse_header().unwrap();
    let var = h.find_var(&["picsim", "RA0_sensor"]).expect("RA0_sensor");
    assert_eq!(var.var_type, vcd::VarType::Real);
    let code = var.code;
    let mut volts = Vec::new();
    for cmd in p {
        match cmd.unwrap() {
            vcd::Command::ChangeReal(i, v) if i == code => volts.push(v),
            vcd::Command::ChangeScalar(i, v) if i == code => panic!("RA0_sensor is set to {v}"),
            _ => {}
        }
    }
    assert!(
        volts.len() > 10 && volts.iter().any(|v| *v > 0.1),
        "{volts:?}"
    );
}

/// #22 point 16: the README and the docs point only at files that exist,
/// say how to install picsim, and reach the trace formats, the board and
/// the maze formats; `run --help` points at the docs, not at a file that
/// is not in the repository.
#[test]
fn readme_and_docs_links_resolve() {
    let readme = std::fs::read_to_string(root().join("README.md")).unwrap();
    assert!(readme.contains("cargo install --path ."), "no install step");
    for doc in [
        "docs/traces.md",
        "peripherals/BOARD.md",
        "peripherals/MAZES.md",
    ] {
        assert!(
            readme.contains(&format!("]({doc}")),
            "README does not link {doc}"
        );
    }
    let mut files = vec![root().join("README.md")];
    for e in std::fs::read_dir(root().join("docs")).unwrap() {
        files.push(e.unwrap().path());
    }
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        assert!(!text.contains("shared/oracle/README.md"), "{}", f.display());
        for part in text.split("](").skip(1) {
            let target = part.split(')').next().unwrap();
            let path = target.split('#').next().unwrap();
            if path.is_empty() || path.contains("://") {
                continue;
            }
            let full = f.parent().unwrap().join(path);
            assert!(
                full.exists(),
                "{}: link to {target} does not resolve",
                f.display()
            );
        }
    }
    let s = Scratch::new("cli_help_docs", &[]);
    let (_, help, _) = picsim_out(&s.dir, &["run", "--help"]);
    assert!(!help.contains("shared/oracle"), "{help}");
    assert!(help.contains("docs/traces.md"), "{help}");
}

/// Shell completions and the manual page come from the same definition
/// as `--help`, so they cannot go stale.
#[test]
fn completions_and_man_page() {
    let s = Scratch::new("cli_completions", &[]);
    for (shell, marker) in [
        ("bash", "_picsim()"),
        ("zsh", "#compdef picsim"),
        ("fish", "complete -c picsim"),
    ] {
        let (code, out, err) = picsim_out(&s.dir, &["completions", shell]);
        assert_eq!(code, 0, "{shell}: {err}");
        assert!(out.contains(marker), "{shell}: {out:.300}");
        assert!(out.contains("trace-insn"), "{shell}: no run options");
    }
    let (code, _, err) = picsim_out(&s.dir, &["completions", "tcsh"]);
    assert_eq!(code, 2, "{err}");
    let (code, man, err) = picsim_out(&s.dir, &["man"]);
    assert_eq!(code, 0, "{err}");
    assert!(man.contains(".TH picsim 1"), "{man:.300}");
    let (code, man, err) = picsim_out(&s.dir, &["man", "run"]);
    assert_eq!(code, 0, "{err}");
    assert!(man.contains(".TH picsim-run 1"), "{man:.300}");
    assert!(man.contains(r"\-\-stop\-at"), "{man:.300}");
    let (code, _, err) = picsim_out(&s.dir, &["man", "nosuch"]);
    assert_eq!(code, 2);
    assert_eq!(
        err.trim_end(),
        "picsim: error: man: 'nosuch' is not a subcommand of `picsim`"
    );
}

/// #18: INHX8S (`-a inhx8s`, or `list f=inhx8s` in the source) writes
/// OUT.hxl and OUT.hxh instead of OUT.hex, as gpasm does; the corpus source
/// tests/corpus/gp/mi33_list_f_inhx8s.asm holds gpasm's files.
#[test]
fn asm_inhx8s_writes_the_split_files() {
    let gp = root().join("firmware-asm/tests/corpus/gp");
    let src = std::fs::read(gp.join("mi33_list_f_inhx8s.asm")).unwrap();
    let s = Scratch::new("cli_inhx8s", &[("s.asm", &src)]);
    let (code, err) = picsim(&s.dir, &["asm", "s.asm", "-o", "fw.hex"]);
    assert_eq!(code, 0, "{err}");
    assert!(!s.path("fw.hex").exists(), "no fw.hex for INHX8S");
    for ext in ["hxl", "hxh"] {
        assert_eq!(
            std::fs::read_to_string(s.path(&format!("fw.{ext}"))).unwrap(),
            std::fs::read_to_string(gp.join(format!("mi33_list_f_inhx8s.{ext}"))).unwrap(),
            "{ext}"
        );
    }
    // The command line's format wins over the source's (gpasm's -a).
    let (code, err) = picsim(&s.dir, &["asm", "s.asm", "-o", "b.hex", "-a", "inhx32"]);
    assert_eq!(code, 0, "{err}");
    assert!(s.path("b.hex").exists() && !s.path("b.hxl").exists());
    let (code, err) = picsim(&s.dir, &["asm", "s.asm", "-o", "c.hex", "-a", "inhx8s"]);
    assert_eq!(code, 0, "{err}");
    assert!(s.path("c.hxl").exists() && s.path("c.hxh").exists());
}
