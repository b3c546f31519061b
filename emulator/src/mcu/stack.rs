//! The 8-level hardware return stack: push, pop, and the overflow and
//! underflow warnings.

use super::{Mcu, Warning};

impl Mcu {
    /// Push a return address; `cycle`/`pc` locate the pushing instruction
    /// for the overflow warning.
    #[inline(always)]
    pub(crate) fn push(&mut self, v: u16, cycle: u64, pc: u16) {
        self.stack[(self.sp & 7) as usize] = v;
        self.sp = (self.sp + 1) & 7;
        if self.depth == 8 {
            self.stack_overflow(cycle, pc);
        } else {
            self.depth += 1;
        }
    }

    #[cold]
    fn stack_overflow(&mut self, cycle: u64, pc: u16) {
        self.stack_overflows += 1;
        self.warnings.push(Warning::StackOverflow { cycle, pc });
    }

    /// Pop a return address (see [`Mcu::push`]).
    #[inline(always)]
    pub(crate) fn pop(&mut self, cycle: u64, pc: u16) -> u16 {
        self.sp = (self.sp + 7) & 7;
        if self.depth == 0 {
            self.stack_underflow(cycle, pc);
        } else {
            self.depth -= 1;
        }
        self.stack[(self.sp & 7) as usize]
    }

    #[cold]
    fn stack_underflow(&mut self, cycle: u64, pc: u16) {
        self.warnings.push(Warning::StackUnderflow { cycle, pc });
    }
}
