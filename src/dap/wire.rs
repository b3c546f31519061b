//! The Debug Adapter Protocol's framing: a header block (`Content-Length:
//! N`, other headers ignored, each line ending in CRLF or LF) and a blank
//! line, then N bytes of JSON. Total: any byte stream gives frames, bad
//! frames (no length, too long, not JSON) or the end, never a panic
//! (`tests/cli/dap.rs` feeds it garbage).

use std::io::{self, BufRead, Read, Write};

use serde_json::Value;

/// The longest message body accepted, in bytes.
pub const MAX_BODY: usize = 16 << 20;

/// The longest header line accepted, in bytes.
const MAX_HEADER_LINE: u64 = 1024;

/// What one frame of the input gave.
#[derive(Debug)]
pub enum Frame {
    /// A JSON message.
    Message(Value),
    /// A frame that is not a message: the one-line reason.
    Bad(String),
}

/// Read the next frame; `Ok(None)` at the end of the input (also in the
/// middle of a frame: there is nothing left to answer).
pub fn read_frame(r: &mut impl BufRead) -> io::Result<Option<Frame>> {
    let mut length: Option<Result<usize, String>> = None;
    let mut any_header = false;
    loop {
        let mut line = Vec::new();
        let n = r
            .by_ref()
            .take(MAX_HEADER_LINE)
            .read_until(b'\n', &mut line)?;
        if n == 0 {
            return Ok(None);
        }
        if !line.ends_with(b"\n") {
            // Over-long line: skip the rest of it.
            let mut rest = Vec::new();
            r.read_until(b'\n', &mut rest)?;
            length = Some(Err("a header line longer than 1024 bytes".into()));
            any_header = true;
            continue;
        }
        let text = String::from_utf8_lossy(&line);
        let text = text.trim_end_matches(['\r', '\n']);
        if text.is_empty() {
            if !any_header {
                // Blank lines between frames.
                continue;
            }
            break;
        }
        any_header = true;
        if let Some((name, value)) = text.split_once(':') {
            if name.trim().eq_ignore_ascii_case("content-length") {
                length = Some(
                    value
                        .trim()
                        .parse::<usize>()
                        .map_err(|_| format!("Content-Length '{}' is not a number", value.trim())),
                );
            }
        }
    }
    let len = match length {
        None => {
            return Ok(Some(Frame::Bad(
                "a header block without Content-Length".into(),
            )))
        }
        Some(Err(e)) => return Ok(Some(Frame::Bad(e))),
        Some(Ok(n)) if n > MAX_BODY => {
            // Skip the body so the next frame is read from its start.
            let skipped = io::copy(&mut r.by_ref().take(n as u64), &mut io::sink())?;
            if skipped < n as u64 {
                return Ok(None);
            }
            return Ok(Some(Frame::Bad(format!(
                "a message of {n} bytes (at most {MAX_BODY})"
            ))));
        }
        Some(Ok(n)) => n,
    };
    let mut body = vec![0; len];
    match r.read_exact(&mut body) {
        Ok(()) => {}
        Err(e) if e.kind() == io::ErrorKind::UnexpectedEof => return Ok(None),
        Err(e) => return Err(e),
    }
    Ok(Some(match serde_json::from_slice::<Value>(&body) {
        Ok(v) => Frame::Message(v),
        Err(e) => Frame::Bad(format!("the message is not JSON: {e}")),
    }))
}

/// Write one message with its header, and flush.
pub fn write_frame(w: &mut impl Write, msg: &Value) -> io::Result<()> {
    let body = msg.to_string();
    write!(w, "Content-Length: {}\r\n\r\n{body}", body.len())?;
    w.flush()
}

/// Standard base64 (RFC 4648, with padding): `readMemory`'s data.
pub fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for (i, shift) in [18, 12, 6, 0].into_iter().enumerate() {
            if i <= c.len() {
                s.push(A[(n >> shift) as usize & 63] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frames(input: &[u8]) -> Vec<String> {
        let mut r = io::Cursor::new(input.to_vec());
        let mut v = Vec::new();
        while let Some(f) = read_frame(&mut r).unwrap() {
            v.push(match f {
                Frame::Message(m) => m.to_string(),
                Frame::Bad(e) => format!("bad: {e}"),
            });
        }
        v
    }

    #[test]
    fn frames_bad_frames_and_the_end() {
        let got = frames(
            b"Content-Length: 7\r\n\r\n{\"a\":1}\r\n\
              Content-Type: x\nContent-Length: 2\n\n[]\
              Content-Length: 3\r\n\r\n{x}\
              Foo: bar\r\n\r\n\
              Content-Length: -1\r\n\r\n\
              Content-Length: 99999999999\r\n\r\n\
              Content-Length: 10\r\n\r\n{\"a\"",
        );
        assert_eq!(
            got,
            [
                "{\"a\":1}",
                "[]",
                "bad: the message is not JSON: key must be a string at line 1 column 2",
                "bad: a header block without Content-Length",
                "bad: Content-Length '-1' is not a number",
            ]
        );
    }

    #[test]
    fn base64_of_rfc4648_vectors() {
        for (i, o) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(i.as_bytes()), o);
        }
    }
}
