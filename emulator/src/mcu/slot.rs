//! [`Slot`]: an index into the chip's data storage (`Mcu::regs`) that is
//! in range by construction.
//!
//! A `Slot` holds a value below [`SLOTS`]: its field is private and
//! [`Slot::new`], the only constructor that takes a number, checks. `regs`
//! is a `[u8; SLOTS]`. The predecoder makes the class B operands of the
//! hot loop from the slot maps through `Slot::new` (`ops::Maps::operand`:
//! a map entry below `SLOTS` is a storage slot; the SFR path's entries
//! have `SPECIAL` set and are refused), and a class B op is built only
//! from a `Slot` (`ops::Op::plain`): that is why the hot loop's unchecked
//! index of `regs` (`ram!` in `exec.rs`) is in bounds.

/// Number of storage slots: the length of `Mcu::regs` (one per 9-bit data
/// address; the slot maps send mirrored addresses to one slot).
pub(crate) const SLOTS: usize = 512;

/// A storage slot: an index below [`SLOTS`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Slot(u16);

impl Slot {
    /// `i` as a slot, `None` when it is out of range (which every slot-map
    /// entry of the SFR path is, having `SPECIAL` set).
    #[inline]
    pub(crate) const fn new(i: u16) -> Option<Slot> {
        if (i as usize) < SLOTS {
            Some(Slot(i))
        } else {
            None
        }
    }

    /// The index.
    #[inline(always)]
    pub(crate) const fn get(self) -> u16 {
        self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::part::Part;

    #[test]
    fn only_in_range_values_are_slots() {
        assert_eq!(Slot::new(0x1FF).map(Slot::get), Some(0x1FF));
        assert_eq!(Slot::new(SLOTS as u16), None);
        // The SFR path's map entries (`SPECIAL` set) are no slots.
        assert_eq!(Slot::new(super::super::SPECIAL | 0x0E), None);
    }

    #[test]
    fn every_plain_map_entry_is_a_slot() {
        // A map entry without `SPECIAL` is plain storage: it must be a slot
        // (else the predecoder would send the access to the SFR path).
        for part in [
            Part::Pic16f873a,
            Part::Pic16f874a,
            Part::Pic16f876a,
            Part::Pic16f877a,
        ] {
            let (read, write) = super::super::slot_maps_for(part);
            for &e in read.iter().chain(&write) {
                assert_eq!(
                    e & super::super::SPECIAL == 0,
                    Slot::new(e).is_some(),
                    "{e:#x}"
                );
            }
        }
    }
}
