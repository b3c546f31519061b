//! Pins seen from the board: which pin edges are recorded and which of them
//! stop [`Mcu::run_until`].

use super::Mcu;
use crate::pins::{Pin, PinEdge};

impl Mcu {
    /// Report changes of these pins' driven levels as [`PinEdge`]s and stop
    /// [`Mcu::run_until`] with [`StopReason::PinChange`] when one changes.
    pub fn watch_pins(&mut self, pins: &[Pin]) {
        for p in pins {
            self.watch_mask |= 1u64 << p.index();
        }
    }

    /// Stop reporting these pins' changes (undo [`Mcu::watch_pins`] and
    /// [`Mcu::watch_pins_delayed`]).
    pub fn unwatch_pins(&mut self, pins: &[Pin]) {
        for p in pins {
            self.watch_mask &= !(1u64 << p.index());
            self.lazy_mask &= !(1u64 << p.index());
        }
    }

    /// Report changes of these pins as [`PinEdge`]s like
    /// [`Mcu::watch_pins`], but stop [`Mcu::run_until`] with
    /// [`StopReason::PinChange`] only `delay` cycles after the first edge
    /// not yet taken (a board part that only needs to see its edges by
    /// then: a UART receiver decoding a frame). It replaces an ordinary
    /// watch of the same pins; a later [`Mcu::watch_pins`] wins again.
    pub fn watch_pins_delayed(&mut self, pins: &[Pin], delay: u64) {
        for p in pins {
            self.watch_mask &= !(1u64 << p.index());
            self.lazy_mask |= 1u64 << p.index();
            self.lazy_delay[p.index()] = delay;
        }
    }

    /// Move the edges recorded so far into `out` (in cycle order); a
    /// pending delayed stop is no longer needed.
    pub fn take_edges(&mut self, out: &mut Vec<PinEdge>) {
        out.append(&mut self.edges);
        self.lazy_stop = u64::MAX;
    }

    /// Declare whether something outside can still change input pins; when
    /// not, SLEEP with no internal wake source ends the run.
    pub fn set_external_inputs(&mut self, possible: bool) {
        self.external_inputs = possible;
    }

    /// Record a level change of pin outputs for the board.
    pub(crate) fn push_edge(&mut self, edge: PinEdge) {
        let bit = 1u64 << edge.pin.index();
        if self.watch_mask & bit != 0 {
            self.edges.push(edge);
            self.pin_stop = true;
            self.next_event = self.cycle;
        } else if self.lazy_mask & bit != 0 {
            self.edges.push(edge);
            let at = edge.cycle + self.lazy_delay[edge.pin.index()];
            if at < self.lazy_stop {
                self.lazy_stop = at;
                self.next_event = self.next_event.min(at);
            }
        }
    }
}
