//! Where code goes: `org`, `res`, and the bank and page selection
//! directives `banksel`, `bankisel`, `pagesel`, `pageselw`.

use picsim_emulator::isa::Insn;

use super::super::{err, Asm, E};
use super::{Select, Stmt};

impl Asm<'_> {
    /// `org addr`: set the address (in the EEPROM region, gpasm's HEX-byte
    /// addressing: see `Asm::put_eeprom_word`), then the label. Object
    /// mode has sections instead (Error 1102).
    pub(super) fn org(&mut self, s: &Stmt) -> Result<(), E> {
        if self.reloc.is_some() {
            return err(
                Some(1102),
                "org in relocatable mode: use an absolute section (name code ADDR)",
                s.opcol,
            );
        }
        let v = self.eval_str(s.rest, s.rest_col)?;
        if !(0..=u32::MAX as i64).contains(&v) {
            return err(
                Some(220),
                format!("Address exceeds maximum range for this processor: org 0x{v:X}"),
                s.rest_col,
            );
        }
        if (0x2100..0x2200).contains(&v) {
            // gpasm addresses the EEPROM region in HEX bytes: each
            // EEPROM byte takes two, so org 0x2100 + 2n is byte n.
            // gpasm 1.4 does so only below org 0x2200 (bytes 0-127):
            // org 0x2200 is the word 0x2200 (BADROM, Warning 220).
            // An odd org is an odd HEX byte address: the words go
            // one byte up (see put_eeprom_word).
            self.pc = 0x2100 + (v as u32 - 0x2100) / 2;
            self.ee_odd = v % 2 != 0;
        } else {
            self.pc = v as u32;
            self.ee_odd = false;
        }
        if let Some(l) = self.cur_list.as_mut() {
            l.addr = Some(v as u32);
        }
        self.place_label(s)
    }

    /// `res n`: n erased words (0x3FFF), as gpasm writes them in absolute
    /// mode (in an object's data section: n bytes reserved).
    pub(super) fn res(&mut self, s: &Stmt) -> Result<(), E> {
        self.place_label(s)?;
        let n = self.eval_str(s.rest, s.rest_col)?;
        if !(0..=0x2200).contains(&n) {
            return err(Some(126), format!("res count {n} out of range"), s.rest_col);
        }
        if self.reloc_res(n) {
            return Ok(());
        }
        for _ in 0..n {
            self.put_word(0x3FFF, s.opcol)?;
        }
        Ok(())
    }

    /// `banksel`, `bankisel`, `pagesel`: the `bcf`/`bsf` pairs of the bank or
    /// page bits (relocatable operands through `reloc_select`).
    pub(super) fn select(&mut self, which: Select, s: &Stmt) -> Result<(), E> {
        self.place_label(s)?;
        if self.reloc_select(which, s.rest, s.rest_col, s.opcol)? {
            return Ok(());
        }
        let v = self.eval_str(s.rest, s.rest_col)?;
        let opcol = s.opcol;
        match which {
            Select::Banksel => {
                let bank = (v >> 7) & 3;
                self.bit_op(bank & 1 != 0, 3, 5, opcol)?;
                self.bit_op(bank & 2 != 0, 3, 6, opcol)?;
            }
            Select::Bankisel => self.bit_op((v >> 8) & 1 != 0, 3, 7, opcol)?,
            Select::Pagesel => {
                let page = (v >> 11) & 3;
                self.bit_op(page & 1 != 0, 0x0A, 3, opcol)?;
                self.bit_op(page & 2 != 0, 0x0A, 4, opcol)?;
            }
        }
        Ok(())
    }

    /// `pageselw k`: `movlw` of the page number, `movwf PCLATH`.
    pub(super) fn pageselw(&mut self, s: &Stmt) -> Result<(), E> {
        self.place_label(s)?;
        let v = self.eval_str(s.rest, s.rest_col)?;
        // gpasm 1.4 loads the page number (not the PCLATH bits).
        self.put_insn(
            Insn::Movlw {
                k: ((v >> 11) & 3) as u8,
            },
            s.opcol,
        )?;
        self.put_insn(Insn::Movwf { f: 0x0A }, s.opcol)
    }

    /// `bsf f,b` when `set`, else `bcf f,b`.
    fn bit_op(&mut self, set: bool, f: u8, b: u8, col: usize) -> Result<(), E> {
        let insn = if set {
            Insn::Bsf { f, b }
        } else {
            Insn::Bcf { f, b }
        };
        self.put_insn(insn, col)
    }
}
