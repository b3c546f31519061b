//! Pin identities and the pin-level records the chip exchanges with the board.
//!
//! The board side (crate `picsim-peripherals`) sees the chip only through
//! these types and through time (`Cycle`): it reads each pin's driven level
//! and direction, sets external digital levels or analog voltages on pins, and
//! is told of every change of a watched pin's level with the cycle it
//! happened on.

use std::fmt;

/// An I/O port of the PIC16F877A (40-pin package).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Port {
    A = 0,
    B = 1,
    C = 2,
    D = 3,
    E = 4,
}

impl Port {
    /// All five ports in order.
    pub const ALL: [Port; 5] = [Port::A, Port::B, Port::C, Port::D, Port::E];

    /// Number of implemented bits: RA0-RA5, RB/RC/RD 0-7, RE0-RE2.
    pub fn width(self) -> u8 {
        match self {
            Port::A => 6,
            Port::E => 3,
            _ => 8,
        }
    }

    /// The port's letter.
    pub fn letter(self) -> char {
        (b'A' + self as u8) as char
    }
}

/// One port pin, e.g. `Pin::new(Port::C, 2)` for RC2.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Pin {
    /// The port.
    pub port: Port,
    /// Bit number within the port, `0..port.width()`.
    pub bit: u8,
}

impl Pin {
    /// A pin; `None` when the bit does not exist on that port.
    pub fn new(port: Port, bit: u8) -> Option<Pin> {
        (bit < port.width()).then_some(Pin { port, bit })
    }

    /// Index 0..40 (port * 8 + bit), for flat tables and bit masks.
    pub fn index(self) -> usize {
        self.port as usize * 8 + self.bit as usize
    }

    /// The pin with [`Pin::index`] `i`, if it exists.
    pub fn from_index(i: usize) -> Option<Pin> {
        let port = *Port::ALL.get(i / 8)?;
        Pin::new(port, (i % 8) as u8)
    }

    /// Parse `RA0`, `rc2`, `RE1` (the datasheet's pin names).
    pub fn parse(name: &str) -> Option<Pin> {
        let n = name.trim().to_ascii_uppercase();
        let b = n.as_bytes();
        if b.len() != 3 || b[0] != b'R' {
            return None;
        }
        let port = match b[1] {
            b'A' => Port::A,
            b'B' => Port::B,
            b'C' => Port::C,
            b'D' => Port::D,
            b'E' => Port::E,
            _ => return None,
        };
        let bit = (b[2] as char).to_digit(10)? as u8;
        Pin::new(port, bit)
    }
}

impl fmt::Display for Pin {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "R{}{}", self.port.letter(), self.bit)
    }
}

/// A change of the level the chip drives on a pin (or of its direction,
/// which changes the level seen by the board), at `cycle`: the instruction
/// cycle in which the write that caused it took effect.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PinEdge {
    /// Instruction cycle of the change.
    pub cycle: u64,
    /// The pin.
    pub pin: Pin,
    /// The new level: `Some(true/false)` while the chip drives the pin,
    /// `None` when it became an input (high impedance).
    pub level: Option<bool>,
}
