//! `picsim dap` driven by a scripted DAP client over pipes, on the
//! debugger tests' program (tests/debugger/prog.asm: a TMR0 interrupt and
//! the CALL chain loop -> level1 -> level2): the whole session of a DAP
//! client (initialize, launch, line breakpoints, configurationDone,
//! continue, stopped, stackTrace, scopes, variables, stepping, stepBack,
//! reverseContinue, pause, disconnect) with its values, and bad input.

use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::mpsc;
use std::time::Duration;

use crate::common::{bin, picsim_out, Scratch};
use proptest::prelude::*;
use serde_json::{json, Value};

const PROG: &str = include_str!("../debugger/prog.asm");

/// The line of `prog.asm` whose text (trimmed) is `text`.
fn line_of(text: &str) -> u64 {
    PROG.lines().position(|l| l.trim() == text).expect(text) as u64 + 1
}

/// A DAP client on a `picsim dap` child process.
struct Client {
    child: Child,
    stdin: ChildStdin,
    rx: mpsc::Receiver<Value>,
    seq: u64,
    /// Messages read but not yet asked for.
    seen: Vec<Value>,
}

fn read_message(r: &mut impl BufRead) -> Option<Value> {
    let mut len = None;
    loop {
        let mut line = String::new();
        if r.read_line(&mut line).ok()? == 0 {
            return None;
        }
        let line = line.trim_end();
        if line.is_empty() {
            break;
        }
        if let Some(v) = line.strip_prefix("Content-Length: ") {
            len = v.parse().ok();
        }
    }
    let mut body = vec![0; len?];
    r.read_exact(&mut body).ok()?;
    Some(serde_json::from_slice(&body).expect("the server writes JSON"))
}

impl Client {
    fn start(s: &Scratch) -> Client {
        let mut child = Command::new(bin())
            .arg("dap")
            .current_dir(&s.dir)
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let stdin = child.stdin.take().unwrap();
        let mut out = BufReader::new(child.stdout.take().unwrap());
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            while let Some(m) = read_message(&mut out) {
                if tx.send(m).is_err() {
                    break;
                }
            }
        });
        Client {
            child,
            stdin,
            rx,
            seq: 0,
            seen: Vec::new(),
        }
    }

    fn raw(&mut self, bytes: &[u8]) {
        self.stdin.write_all(bytes).unwrap();
        self.stdin.flush().unwrap();
    }

    /// Send a request; its sequence number.
    fn send(&mut self, command: &str, args: Value) -> u64 {
        self.seq += 1;
        let body =
            json!({"seq": self.seq, "type": "request", "command": command, "arguments": args})
                .to_string();
        self.raw(format!("Content-Length: {}\r\n\r\n{body}", body.len()).as_bytes());
        self.seq
    }

    /// The next message matching `pred` (earlier ones are kept).
    fn wait(&mut self, what: &str, pred: impl Fn(&Value) -> bool) -> Value {
        if let Some(i) = self.seen.iter().position(&pred) {
            return self.seen.remove(i);
        }
        loop {
            let m = self
                .rx
                .recv_timeout(Duration::from_secs(60))
                .unwrap_or_else(|_| panic!("no {what}; seen {:?}", self.seen));
            if pred(&m) {
                return m;
            }
            self.seen.push(m);
        }
    }

    fn response(&mut self, seq: u64) -> Value {
        self.wait(&format!("response to {seq}"), |m| {
            m["type"] == "response" && m["request_seq"] == seq
        })
    }

    /// Send a request and expect success: the response's body.
    fn ok(&mut self, command: &str, args: Value) -> Value {
        let seq = self.send(command, args);
        let r = self.response(seq);
        assert_eq!(r["success"], true, "{command}: {r}");
        assert_eq!(r["command"], command);
        r["body"].clone()
    }

    /// Send a request and expect an error response: its message.
    fn err(&mut self, command: &str, args: Value) -> String {
        let seq = self.send(command, args);
        let r = self.response(seq);
        assert_eq!(r["success"], false, "{command}: {r}");
        r["message"].as_str().unwrap().to_string()
    }

    fn event(&mut self, name: &str) -> Value {
        self.wait(name, |m| m["type"] == "event" && m["event"] == name)["body"].clone()
    }

    /// The top frame's (pc, line) and the frames' pcs.
    fn frames(&mut self) -> Vec<(String, u64)> {
        let b = self.ok("stackTrace", json!({"threadId": 1}));
        b["stackFrames"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| {
                (
                    f["instructionPointerReference"]
                        .as_str()
                        .unwrap()
                        .to_string(),
                    f["line"].as_u64().unwrap(),
                )
            })
            .collect()
    }

    fn eval(&mut self, e: &str) -> String {
        self.ok("evaluate", json!({"expression": e}))["result"]
            .as_str()
            .unwrap()
            .to_string()
    }

    /// name → value of a variables reference.
    fn vars(&mut self, reference: u64) -> Vec<(String, String, u64)> {
        let b = self.ok("variables", json!({"variablesReference": reference}));
        b["variables"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| {
                (
                    v["name"].as_str().unwrap().to_string(),
                    v["value"].as_str().unwrap().to_string(),
                    v["variablesReference"].as_u64().unwrap(),
                )
            })
            .collect()
    }

    /// Disconnect and wait for the exit: (status, stderr).
    fn finish(mut self) -> (i32, String) {
        self.ok("disconnect", json!({}));
        drop(self.stdin);
        let status = self.child.wait().unwrap();
        let mut err = String::new();
        self.child
            .stderr
            .take()
            .unwrap()
            .read_to_string(&mut err)
            .unwrap();
        (status.code().unwrap_or(-1), err)
    }
}

fn value(vars: &[(String, String, u64)], name: &str) -> String {
    vars.iter()
        .find(|v| v.0 == name)
        .unwrap_or_else(|| panic!("no {name} in {vars:?}"))
        .1
        .clone()
}

fn assembled(name: &str) -> Scratch {
    let s = Scratch::new(name, &[("prog.asm", PROG.as_bytes())]);
    let (code, _, err) = picsim_out(&s.dir, &["asm", "prog.asm", "-o", "prog.hex", "--elf"]);
    assert_eq!(code, 0, "{err}");
    s
}

#[test]
fn a_scripted_session() {
    let s = assembled("dap-session");
    let src = s.path("prog.asm").to_string_lossy().into_owned();
    let mut c = Client::start(&s);

    let caps = c.ok(
        "initialize",
        json!({"adapterID": "picsim", "linesStartAt1": true}),
    );
    assert_eq!(caps["supportsStepBack"], true);
    assert_eq!(caps["supportsConfigurationDoneRequest"], true);
    c.ok("launch", json!({"program": "prog.hex"}));
    c.event("initialized");

    // The label line `level2:` emits no code: the breakpoint moves to the
    // next line that does, `incf depth, f` at 0x001B.
    let label = line_of("level2:");
    let incf = line_of("incf depth, f");
    assert_eq!(incf, label + 1);
    let b = c.ok(
        "setBreakpoints",
        json!({"source": {"path": src}, "breakpoints": [{"line": label}, {"line": 9999}]}),
    );
    let bps = b["breakpoints"].as_array().unwrap();
    assert_eq!(bps[0]["verified"], true);
    assert_eq!(bps[0]["line"], incf);
    assert_eq!(bps[0]["instructionReference"], "0x001B");
    assert_eq!(bps[1]["verified"], false);
    let id = bps[0]["id"].clone();

    c.ok("configurationDone", json!({}));
    let stop = c.event("stopped");
    assert_eq!(stop["reason"], "breakpoint");
    assert_eq!(stop["hitBreakpointIds"], json!([id]));
    assert_eq!(stop["threadId"], 1);

    // level2 called from level1 (returns to 0x001A, line `return`) called
    // from the loop (returns to 0x0015, line `incf count, f`).
    let frames = c.frames();
    let ret1 = PROG.lines().position(|l| l.trim() == "level1:").unwrap() as u64 + 3;
    assert_eq!(
        frames,
        [
            ("0x001B".into(), incf),
            ("0x001A".into(), ret1),
            ("0x0015".into(), line_of("incf count, f")),
        ]
    );
    let threads = c.ok("threads", json!({}));
    assert_eq!(threads["threads"][0]["id"], 1);

    let scopes = c.ok("scopes", json!({"frameId": 1}));
    let names: Vec<&str> = scopes["scopes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["name"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["Registers", "SFRs", "Symbols", "RAM"]);
    let regs = c.vars(scopes["scopes"][0]["variablesReference"].as_u64().unwrap());
    assert_eq!(value(&regs, "W"), "0xA0"); // movlw 0xA0; movwf INTCON
    assert_eq!(value(&regs, "PC"), "0x001B");
    assert_eq!(value(&regs, "INTCON"), "0xA0");
    assert_eq!(value(&regs, "PCLATH"), "0x00");
    // STATUS after power-on (TO, PD set), bank 0, Z from `clrf OPTION_REG`
    // long gone: `movwf` leaves the flags; its bits are children.
    let status = regs.iter().find(|v| v.0 == "STATUS").unwrap().clone();
    let bits = c.vars(status.2);
    assert_eq!(bits.len(), 8);
    assert_eq!(value(&bits, "RP0"), "0");
    assert_eq!(value(&bits, "NOT_TO"), "1");
    let syms = c.vars(scopes["scopes"][2]["variablesReference"].as_u64().unwrap());
    assert_eq!(value(&syms, "depth"), "0x00");
    assert_eq!(value(&syms, "count"), "0x00");
    let sfrs = c.vars(scopes["scopes"][1]["variablesReference"].as_u64().unwrap());
    assert_eq!(value(&sfrs, "TRISB"), "0x00"); // clrf TRISB
    assert_eq!(value(&sfrs, "TRISA"), "0x3F");
    let banks = c.vars(scopes["scopes"][3]["variablesReference"].as_u64().unwrap());
    assert_eq!(banks.len(), 4);
    let bank0 = c.vars(banks[0].2);
    assert_eq!(bank0.first().unwrap().0, "0x020");
    assert_eq!(bank0.len(), 96); // 0x20-0x7F

    // Second hit: depth was incremented once.
    let b = c.ok("continue", json!({"threadId": 1}));
    assert_eq!(b["allThreadsContinued"], true);
    assert_eq!(c.event("stopped")["reason"], "breakpoint");
    assert_eq!(c.eval("depth"), "0x01 (1)");
    assert_eq!(c.eval("count"), "0x01 (1)");
    let mem = c.ok(
        "readMemory",
        json!({"memoryReference": "0x020", "count": 3}),
    );
    // count = 1, ticks = 0, depth = 1.
    assert_eq!(mem["data"], "AQAB");

    // stepIn executes `incf depth, f`: PC 0x001C, depth 2.
    c.ok("stepIn", json!({"threadId": 1}));
    assert_eq!(c.event("stopped")["reason"], "step");
    assert_eq!(c.frames()[0], ("0x001C".into(), incf + 1));
    assert_eq!(c.eval("depth"), "0x02 (2)");

    // stepBack undoes it: the PC and depth of before.
    c.ok("stepBack", json!({"threadId": 1}));
    assert_eq!(c.event("stopped")["reason"], "step");
    assert_eq!(c.frames()[0], ("0x001B".into(), incf));
    assert_eq!(c.eval("depth"), "0x01 (1)");
    // Once more: back to the CALL in level1 that entered level2.
    c.ok("stepBack", json!({"threadId": 1}));
    c.event("stopped");
    let f = c.frames();
    assert_eq!(f[0].0, "0x0019");
    assert_eq!(f.len(), 2);

    // reverseContinue: the previous breakpoint hit, the first one.
    c.ok("reverseContinue", json!({"threadId": 1}));
    assert_eq!(c.event("stopped")["reason"], "breakpoint");
    assert_eq!(c.frames()[0].0, "0x001B");
    assert_eq!(c.eval("depth"), "0x00 (0)");

    // stepOut of level2 returns to level1's `return`; next over it.
    c.ok("stepOut", json!({"threadId": 1}));
    c.event("stopped");
    assert_eq!(c.frames()[0].0, "0x001A");
    assert_eq!(c.eval("depth"), "0x01 (1)");

    // A function breakpoint replaces nothing of the line ones; with no
    // breakpoints at all, continue runs until pause.
    let f = c.ok(
        "setFunctionBreakpoints",
        json!({"breakpoints": [{"name": "nosuch"}]}),
    );
    assert_eq!(f["breakpoints"][0]["verified"], false);
    c.ok(
        "setBreakpoints",
        json!({"source": {"path": src}, "breakpoints": []}),
    );
    c.ok("continue", json!({"threadId": 1}));
    c.ok("pause", json!({"threadId": 1}));
    assert_eq!(c.event("stopped")["reason"], "pause");
    assert!(c.eval("CYCLE").len() > 3);

    // A watchpoint on `ticks` (the ISR's `incf ticks, f`).
    let info = c.ok("dataBreakpointInfo", json!({"name": "ticks"}));
    assert_eq!(info["dataId"], "0x021");
    let d = c.ok(
        "setDataBreakpoints",
        json!({"breakpoints": [{"dataId": "0x021", "accessType": "write"}]}),
    );
    assert_eq!(d["breakpoints"][0]["verified"], true);
    let before = c.eval("ticks");
    c.ok("continue", json!({"threadId": 1}));
    assert_eq!(c.event("stopped")["reason"], "data breakpoint");
    assert_ne!(c.eval("ticks"), before);
    let info = c.ok("dataBreakpointInfo", json!({"name": "TMR0"}));
    assert_eq!(info["dataId"], Value::Null);

    let (code, err) = c.finish();
    assert_eq!(code, 0, "{err}");
    assert!(err.is_empty(), "{err}");
}

/// examples/uart_echo assembled in a scratch directory.
fn uart_echo(name: &str) -> Scratch {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/uart_echo");
    let files = [
        "uart_echo.asm",
        "uart_echo.board.toml",
        "uart_echo.scenario.toml",
        "fails.scenario.toml",
    ];
    let data: Vec<(&str, Vec<u8>)> = files
        .iter()
        .map(|f| (*f, std::fs::read(root.join(f)).unwrap()))
        .collect();
    let refs: Vec<(&str, &[u8])> = data.iter().map(|(f, d)| (*f, d.as_slice())).collect();
    let s = Scratch::new(name, &refs);
    let (code, _, err) = picsim_out(
        &s.dir,
        &["asm", "uart_echo.asm", "-o", "uart_echo.hex", "--elf"],
    );
    assert_eq!(code, 0, "{err}");
    s
}

/// `launch` with a scenario runs its steps as stimulus: a line breakpoint
/// after the firmware reads a received byte sees the bytes the scenario
/// sent, step back goes back over them, and a failing step stops the run
/// as an exception with `picsim test`'s report.
#[test]
fn a_scenario_launch_runs_its_steps() {
    let s = uart_echo("dap-scenario");
    let src = s.path("uart_echo.asm").to_string_lossy().into_owned();
    let text = std::fs::read_to_string(&src).unwrap();
    let line = text
        .lines()
        .position(|l| {
            l.split(';')
                .next()
                .unwrap()
                .split_whitespace()
                .eq(["movwf", "char"])
        })
        .unwrap() as u64
        + 1;
    let mut c = Client::start(&s);
    c.ok("initialize", json!({}));
    c.ok(
        "launch",
        json!({"program": "uart_echo.hex", "scenario": "uart_echo.scenario.toml", "snapshotInterval": 500}),
    );
    c.event("initialized");
    c.ok(
        "setBreakpoints",
        json!({"source": {"path": src}, "breakpoints": [{"line": line}]}),
    );
    c.ok("configurationDone", json!({}));
    assert_eq!(c.event("stopped")["reason"], "breakpoint");
    // "abc\r" was sent after the banner: the first byte read is 'a'.
    assert_eq!(c.eval("W"), "0x61 (97)");
    c.ok("continue", json!({"threadId": 1}));
    assert_eq!(c.event("stopped")["reason"], "breakpoint");
    assert_eq!(c.eval("W"), "0x62 (98)");
    c.ok("reverseContinue", json!({"threadId": 1}));
    assert_eq!(c.event("stopped")["reason"], "breakpoint");
    assert_eq!(c.eval("W"), "0x61 (97)");
    let (code, err) = c.finish();
    assert_eq!(code, 0, "{err}");

    let mut c = Client::start(&s);
    c.ok("initialize", json!({}));
    c.ok(
        "launch",
        json!({"program": "uart_echo.hex", "scenario": "fails.scenario.toml"}),
    );
    c.event("initialized");
    c.ok("configurationDone", json!({}));
    let stop = c.event("stopped");
    assert_eq!(stop["reason"], "exception", "{stop}");
    let (_, out, _) = picsim_out(&s.dir, &["test", "fails.scenario.toml"]);
    assert_eq!(stop["text"], out.lines().next().unwrap(), "{stop}");
    let (code, err) = c.finish();
    assert_eq!(code, 0, "{err}");
}

#[test]
fn stop_on_entry_and_instruction_breakpoints() {
    let s = assembled("dap-entry");
    let mut c = Client::start(&s);
    c.ok("initialize", json!({}));
    c.ok(
        "launch",
        // Slices of one cycle: the run stops at a slice's end before
        // instructions at breakpoints, which must still stop it.
        json!({"program": "prog.elf", "stopOnEntry": true, "board": "bare", "sliceCycles": 1}),
    );
    c.event("initialized");
    let b = c.ok(
        "setInstructionBreakpoints",
        json!({"breakpoints": [{"instructionReference": "0x0010", "offset": 4}]}),
    );
    assert_eq!(b["breakpoints"][0]["instructionReference"], "0x0014");
    assert_eq!(b["breakpoints"][0]["line"], line_of("call level1"));
    c.ok("configurationDone", json!({}));
    assert_eq!(c.event("stopped")["reason"], "entry");
    assert_eq!(c.frames(), [("0x0000".into(), line_of("goto start"))]);
    c.ok("continue", json!({"threadId": 1}));
    assert_eq!(c.event("stopped")["reason"], "breakpoint");
    assert_eq!(c.frames()[0].0, "0x0014");
    // And the next hit is the next time round the loop.
    c.ok("continue", json!({"threadId": 1}));
    assert_eq!(c.event("stopped")["reason"], "breakpoint");
    assert_eq!(c.frames()[0].0, "0x0014");
    assert_eq!(c.eval("count"), "0x01 (1)");
    // Back to the first hit, then past the start of history: the entry.
    c.ok("reverseContinue", json!({"threadId": 1}));
    assert_eq!(c.event("stopped")["reason"], "breakpoint");
    assert_eq!(c.eval("count"), "0x00 (0)");
    c.ok("reverseContinue", json!({"threadId": 1}));
    assert_eq!(c.event("stopped")["reason"], "entry");
    assert_eq!(c.frames()[0].0, "0x0000");
    let (code, _) = c.finish();
    assert_eq!(code, 0);
}

#[test]
fn bad_requests_get_error_responses() {
    let s = assembled("dap-bad");
    let mut c = Client::start(&s);
    assert!(c.err("stackTrace", json!({})).contains("launch"));
    assert_eq!(
        c.err("frobnicate", json!({})),
        "unknown request 'frobnicate'"
    );
    assert!(c
        .err("launch", json!({"program": "nosuch.hex"}))
        .contains("nosuch.hex"));
    assert!(c.err("launch", json!({})).contains("program"));
    // Not JSON, no command, not a message: error responses to request 0.
    let framed = |b: &str| format!("Content-Length: {}\r\n\r\n{b}", b.len()).into_bytes();
    for (bad, why) in [
        (framed("{bad"), "not JSON"),
        (framed(r#"{"seq":1,"x":1}"#), "no 'type'"),
        (framed("[]"), "no 'type'"),
        (
            framed(r#"{"type":"request","seq":77777}"#),
            "without 'command'",
        ),
        (b"X-Other: 1\r\n\r\n".to_vec(), "without Content-Length"),
        (b"Content-Length: x\r\n\r\n".to_vec(), "not a number"),
    ] {
        c.raw(&bad);
        let r = c.wait("error response", |m| m["type"] == "response");
        assert_eq!(r["success"], false, "{r}");
        assert!(r["message"].as_str().unwrap().contains(why), "{why}: {r}");
        let want = if why == "without 'command'" { 77777 } else { 0 };
        assert_eq!(r["request_seq"], want);
    }
    c.ok("launch", json!({"program": "prog.hex"}));
    assert!(c
        .err("variables", json!({"variablesReference": 77}))
        .contains("77"));
    assert!(c
        .err("evaluate", json!({"expression": "nosuch+1"}))
        .contains("nosuch"));
    assert!(c
        .err("stepOut", json!({"threadId": 1}))
        .contains("stack is empty"));
    let (code, err) = c.finish();
    assert_eq!(code, 0);
    assert!(!err.contains("panicked"), "{err}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    /// Any bytes, framed or not: the server answers or ignores them and
    /// ends at the end of its input, never panics.
    #[test]
    fn garbage_never_panics(
        chunks in prop::collection::vec(
            prop_oneof![
                prop::collection::vec(any::<u8>(), 0..64),
                "[ -~]{0,40}".prop_map(|b| {
                    format!("Content-Length: {}\r\n\r\n{b}", b.len()).into_bytes()
                }),
                "[a-zA-Z]{1,12}".prop_map(|c| {
                    let b = format!("{{\"seq\":1,\"type\":\"request\",\"command\":\"{c}\",\"arguments\":{{\"x\":[1]}}}}");
                    format!("Content-Length: {}\r\n\r\n{b}", b.len()).into_bytes()
                }),
            ],
            0..8,
        )
    ) {
        let mut child = Command::new(bin())
            .arg("dap")
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let mut stdin = child.stdin.take().unwrap();
        for c in &chunks {
            let _ = stdin.write_all(c);
        }
        drop(stdin);
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        prop_assert!(!err.contains("panicked"), "{}", err);
        prop_assert_eq!(out.status.code(), Some(0), "{}", err);
    }
}
