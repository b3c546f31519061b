//! Bounded logs owned by the [`crate::Mcu`]: its warnings, the USART's
//! transmitted bytes and the A/D conversions. They live outside the
//! peripherals' state, so no reset (power-on, MCLR, WDT, brown-out) empties
//! them or turns them off; only their reader does (`take`, `clear`).
//!
//! Bound: a log holds at most its capacity; when full it keeps what it has
//! (the oldest entries, in order) and counts every further entry as
//! dropped ([`Log::dropped`]). Taking or clearing the entries makes room
//! again; the dropped count stays (it is the total since power-on).

/// Capacity of [`crate::Mcu::warnings`].
pub const WARNINGS_CAPACITY: usize = 4096;
/// Capacity of [`crate::Mcu::usart_tx_log`] (16 bytes an entry: 16 MiB).
pub const USART_TX_CAPACITY: usize = 1 << 20;
/// Capacity of the A/D conversion log between two
/// [`crate::Mcu::take_adc_conversions`].
pub const ADC_CAPACITY: usize = 1 << 16;

/// A log of at most `capacity` entries that counts what it dropped.
#[derive(Clone, Debug)]
pub struct Log<T> {
    entries: Vec<T>,
    capacity: usize,
    dropped: u64,
}

impl<T> Log<T> {
    /// An empty log holding at most `capacity` entries.
    pub fn new(capacity: usize) -> Log<T> {
        Log {
            entries: Vec::new(),
            capacity,
            dropped: 0,
        }
    }

    /// Append `t`, or count it as dropped when the log is full.
    pub fn push(&mut self, t: T) {
        if self.entries.len() < self.capacity {
            self.entries.push(t);
        } else {
            self.dropped += 1;
        }
    }

    /// [`Log::push`] of what `t` makes, made only when the log has room.
    #[inline(always)]
    pub fn push_with(&mut self, t: impl FnOnce() -> T) {
        if self.entries.len() < self.capacity {
            self.append(t());
        } else {
            self.dropped += 1;
        }
    }

    /// Append `t` to a log with room (out of line: the caller stays light).
    #[cold]
    #[inline(never)]
    fn append(&mut self, t: T) {
        self.entries.push(t);
    }

    /// True when the next entry would be dropped.
    #[inline(always)]
    pub fn is_full(&self) -> bool {
        self.entries.len() >= self.capacity
    }

    /// Count an entry that a full log drops without making it (see
    /// [`Log::is_full`]).
    #[inline(always)]
    pub fn count_dropped(&mut self) {
        debug_assert!(self.is_full());
        self.dropped += 1;
    }

    /// The entries held, oldest first.
    pub fn entries(&self) -> &[T] {
        &self.entries
    }

    /// Entries that did not fit, since the log was created.
    pub fn dropped(&self) -> u64 {
        self.dropped
    }

    /// The most entries the log holds.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Move the entries held into `out` (the dropped count stays).
    pub fn take(&mut self, out: &mut Vec<T>) {
        out.append(&mut self.entries);
    }

    /// Forget the entries held (the dropped count stays).
    pub fn clear(&mut self) {
        self.entries.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_full_log_keeps_the_oldest_and_counts_the_rest() {
        let mut l = Log::new(3);
        for i in 0..5 {
            l.push(i);
        }
        assert_eq!(l.entries(), &[0, 1, 2]);
        assert_eq!(l.dropped(), 2);
        let mut out = Vec::new();
        l.take(&mut out);
        assert_eq!(out, vec![0, 1, 2]);
        l.push(7);
        assert_eq!(l.entries(), &[7]);
        assert_eq!(l.dropped(), 2);
        l.clear();
        assert!(l.entries().is_empty());
    }

    #[test]
    fn push_with_makes_the_entry_only_when_there_is_room() {
        let mut l = Log::new(2);
        let mut made = 0;
        for i in 0..5 {
            l.push_with(|| {
                made += 1;
                i
            });
        }
        assert_eq!(l.entries(), &[0, 1]);
        assert_eq!(l.dropped(), 3);
        assert_eq!(made, 2, "a full log makes nothing");
        assert!(l.is_full());
        l.count_dropped();
        assert_eq!((l.entries().len(), l.dropped()), (2, 4));
    }
}
