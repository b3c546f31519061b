//! A small Intel HEX writer (INHX32: an extended linear address record
//! first, then data records of up to 8 words, little-endian, at byte address
//! 2 x word address, and the end-of-file record), enough for a program image
//! and its configuration word at 2007h.

use std::fmt::Write;

fn record(out: &mut String, addr: u16, kind: u8, data: &[u8]) {
    let mut sum = data.len() as u8;
    sum = sum
        .wrapping_add((addr >> 8) as u8)
        .wrapping_add(addr as u8)
        .wrapping_add(kind);
    write!(out, ":{:02X}{addr:04X}{kind:02X}", data.len()).expect("write to String");
    for &b in data {
        sum = sum.wrapping_add(b);
        write!(out, "{b:02X}").expect("write to String");
    }
    writeln!(out, "{:02X}", sum.wrapping_neg()).expect("write to String");
}

/// The HEX text of `words` (index = word address, `None` = not in the
/// image) and the configuration word.
pub fn write(words: &[Option<u16>], config: u16) -> String {
    let mut out = String::new();
    record(&mut out, 0, 0x04, &[0, 0]);
    let mut a = 0;
    while a < words.len() {
        if words[a].is_none() {
            a += 1;
            continue;
        }
        let start = a;
        let mut data = Vec::new();
        // A record stops at a gap, after 8 words, or at a 16-byte line.
        while a < words.len() && a - start < 8 {
            let Some(w) = words[a] else { break };
            data.extend_from_slice(&w.to_le_bytes());
            a += 1;
            if a % 8 == 0 {
                break;
            }
        }
        record(&mut out, (start * 2) as u16, 0x00, &data);
    }
    record(&mut out, 0x2007 * 2, 0x00, &config.to_le_bytes());
    record(&mut out, 0, 0x01, &[]);
    out
}

#[cfg(test)]
mod tests {
    use picsim_emulator::loader::load_hex;

    #[test]
    fn the_loader_reads_back_what_the_writer_wrote() {
        let mut words = vec![None; 0x2000];
        for (a, w) in [
            (0, 0x2805),
            (1, 0x0000),
            (6, 0x3FFF),
            (7, 0x0123),
            (8, 0x1683),
        ] {
            words[a] = Some(w);
        }
        for (a, w) in words.iter_mut().enumerate().take(0x80A).skip(0x7FC) {
            *w = Some(a as u16 & 0x3FFF);
        }
        words[0x1FFF] = Some(0x2FFF);
        let text = super::write(&words, 0x3F73);
        assert!(text.starts_with(":020000040000FA\n"), "{text}");
        assert!(text.ends_with(":00000001FF\n"));
        let image = load_hex("t.hex", &text).expect("valid HEX");
        assert_eq!(image.program, words);
        assert_eq!(image.config, Some(0x3F73));
        // Words 0 and 1 make one record, 6 and 7 another, and 8 starts a
        // new 16-byte line.
        assert!(text.contains("\n:0400000005280000CF\n"), "{text}");
        assert!(text.contains("\n:04000C00FF3F23018E\n"), "{text}");
        assert!(text.contains("\n:02001000831655\n"), "{text}");
    }
}
