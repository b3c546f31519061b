//! The run's event record, shared by every device: events in cycle order,
//! with motor steps merged into runs.
//!
//! A run is a sequence of steps of one motor in one direction with gaps
//! under 100 ms; it is recorded as one `Steps` event stamped with its
//! first step. While a run is open, other events are held back, then
//! merged by cycle when it closes (runs first on a tie), so the record
//! stays in cycle order.

use crate::event::{Event, EventKind, Motor};

/// A gap between steps that closes a run (s).
pub const RUN_GAP_S: f64 = 0.1;

#[derive(Clone, Copy, Debug)]
struct Run {
    half: i64,
    start: u64,
    last: u64,
}

/// The record.
#[derive(Clone, Debug)]
pub struct EventLog {
    record: bool,
    gap: u64,
    events: Vec<Event>,
    runs: [Option<Run>; 2],
    held: Vec<Event>,
}

impl EventLog {
    /// An empty, recording log for a chip at `cycles_per_second`.
    pub fn new(cycles_per_second: f64) -> EventLog {
        EventLog {
            record: true,
            gap: (RUN_GAP_S * cycles_per_second).round() as u64,
            events: Vec::new(),
            runs: [None, None],
            held: Vec::new(),
        }
    }

    /// Turn recording on or off.
    pub fn set_recording(&mut self, on: bool) {
        self.record = on;
    }

    /// The closed part of the record.
    pub fn events(&self) -> &[Event] {
        &self.events
    }

    /// Move the closed part of the record out.
    pub fn take(&mut self) -> Vec<Event> {
        std::mem::take(&mut self.events)
    }

    /// Record an event (held back while a step run is open).
    pub fn push(&mut self, cycle: u64, kind: EventKind) {
        if self.record {
            let e = Event { cycle, kind };
            if self.runs.iter().any(Option::is_some) {
                self.held.push(e);
            } else {
                self.events.push(e);
            }
        }
    }

    /// `half` half-steps of `motor` at `cycle`: extend its open run or
    /// close the open runs and start a new one.
    pub fn step(&mut self, motor: Motor, cycle: u64, half: i64) {
        if !self.record {
            return;
        }
        let m = motor as usize;
        if let Some(r) = &mut self.runs[m] {
            if r.half.signum() == half.signum() && cycle.saturating_sub(r.last) < self.gap {
                r.half += half;
                r.last = cycle;
                return;
            }
            self.flush();
        }
        self.runs[m] = Some(Run {
            half,
            start: cycle,
            last: cycle,
        });
    }

    /// Close the open runs: emit them merged by cycle with the events held
    /// back while they were open (runs first on a tie).
    pub fn flush(&mut self) {
        let mut runs: Vec<Event> = Vec::new();
        for (m, r) in self.runs.iter_mut().enumerate() {
            if let Some(r) = r.take() {
                let motor = if m == 0 { Motor::Drive } else { Motor::Steer };
                runs.push(Event {
                    cycle: r.start,
                    kind: EventKind::Steps {
                        motor,
                        steps: r.half as f64 / 2.0,
                        until: r.last,
                    },
                });
            }
        }
        runs.sort_by_key(|e| e.cycle); // stable: drive before steer on a tie
        let held = std::mem::take(&mut self.held);
        let (mut a, mut b) = (runs.into_iter().peekable(), held.into_iter().peekable());
        loop {
            let take_run = match (a.peek(), b.peek()) {
                (Some(x), Some(y)) => x.cycle <= y.cycle,
                (Some(_), None) => true,
                (None, Some(_)) => false,
                (None, None) => break,
            };
            let e = if take_run { a.next() } else { b.next() };
            self.events.extend(e);
        }
    }
}
