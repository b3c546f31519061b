//! The MSSP as an I²C slave (DS39582 §9.4.3, §9.4.4) through the chip's
//! open-drain RC3/SCL and RC4/SDA: the test is the bus master (pull-ups
//! give the high level), the firmware's part is played with register
//! accesses at exact cycles.
use crate::util::*;
use picsim_emulator::isa::Insn;
use picsim_emulator::pins::{Pin, Port};
use picsim_emulator::sfr::addr;
use picsim_emulator::Mcu;

const SSPIF: u8 = 0x08;
const BF: u8 = 0x01;
const UA: u8 = 0x02;
const RW: u8 = 0x04;
const S: u8 = 0x08;
const P: u8 = 0x10;
const DA: u8 = 0x20;
const CKP: u8 = 0x10;
const SSPOV: u8 = 0x40;
/// Half a bit of the test master, in cycles.
const H: u64 = 6;

fn scl() -> Pin {
    Pin::new(Port::C, 3).unwrap()
}
fn sda() -> Pin {
    Pin::new(Port::C, 4).unwrap()
}

/// The bus master: drives its lines at exact cycles (open drain: low, or
/// released to the pull-up), waits for SCL when a slave stretches it.
struct Master {
    t: u64,
}

impl Master {
    fn at(&mut self, m: &mut Mcu, c: u64) {
        self.t = c;
        while m.cycle() < c {
            m.run_until(c);
        }
    }
    fn line(&mut self, m: &mut Mcu, pin: Pin, low: bool) {
        m.set_pin_level(pin, Some(!low));
    }
    /// Release SCL at `t` and wait for it to be high (clock stretching);
    /// `t` is then the cycle it rose.
    fn scl_high(&mut self, m: &mut Mcu) {
        let t = self.t;
        self.at(m, t);
        self.line(m, scl(), false);
        while !m.pin_level(scl()) {
            assert!(m.cycle() < t + 10_000, "SCL held low since {t}");
            let c = m.cycle() + 1;
            self.at(m, c);
        }
        self.t = m.cycle();
    }
    fn start(&mut self, m: &mut Mcu) {
        let t = self.t;
        self.at(m, t);
        self.line(m, sda(), true);
        self.at(m, t + H);
        self.line(m, scl(), true);
        self.t += H;
    }
    /// Clock one bit out (`Some`) or in (`None`); returns SDA at the middle
    /// of the high time and the cycle of the falling edge.
    fn bit(&mut self, m: &mut Mcu, out: Option<bool>) -> (bool, u64) {
        let t = self.t;
        self.at(m, t + 1);
        self.line(m, sda(), out == Some(false));
        self.t = t + H;
        self.scl_high(m);
        let mid = self.t + H / 2;
        self.at(m, mid);
        let level = m.pin_level(sda());
        let fall = self.t + H;
        self.at(m, fall);
        self.line(m, scl(), true);
        self.t = fall;
        (level, fall)
    }
    /// Send a byte; returns the ACK (true = SDA low) and the cycle of the
    /// 8th and 9th falling edges.
    fn write(&mut self, m: &mut Mcu, byte: u8) -> (bool, u64, u64) {
        let mut f8 = 0;
        for i in (0..8).rev() {
            f8 = self.bit(m, Some(byte >> i & 1 != 0)).1;
        }
        let (level, f9) = self.bit(m, None);
        (!level, f8, f9)
    }
    /// Receive a byte and answer `ack`; returns it and the 9th falling edge.
    fn read(&mut self, m: &mut Mcu, ack: bool) -> (u8, u64) {
        let mut v = 0u8;
        for _ in 0..8 {
            v = v << 1 | u8::from(self.bit(m, None).0);
        }
        let f9 = self.bit(m, Some(!ack)).1;
        (v, f9)
    }
    fn restart(&mut self, m: &mut Mcu) {
        let t = self.t;
        self.at(m, t + 1);
        self.line(m, sda(), false);
        self.t = t + H;
        self.scl_high(m);
        self.t += H;
        self.start(m);
    }
    fn stop(&mut self, m: &mut Mcu) {
        let t = self.t;
        self.at(m, t + 1);
        self.line(m, sda(), true);
        self.t = t + H;
        self.scl_high(m);
        let t = self.t + H;
        self.at(m, t);
        self.line(m, sda(), false);
        self.t = t + H;
    }
}

/// A slave at 7-bit address 50h (SSPADD = A0h), SSPM `sspm`, both lines
/// pulled up; the master starts at cycle 10.
fn slave(sspm: u8, sspadd: u8, insns: &[Insn]) -> (Mcu, Master) {
    let mut m = chip(insns, CFG_RC_NOWDT);
    m.set_pin_level(scl(), Some(true));
    m.set_pin_level(sda(), Some(true));
    m.write(addr::TRISC, 0xFF);
    m.write(addr::SSPADD, sspadd);
    m.write(addr::SSPCON, 0x30 | sspm); // SSPEN, CKP
    (m, Master { t: 10 })
}

fn sspif(m: &Mcu) -> bool {
    m.peek(addr::PIR1) & SSPIF != 0
}
fn stat(m: &Mcu) -> u8 {
    m.peek(addr::SSPSTAT)
}
fn clear_sspif(m: &mut Mcu) {
    let v = m.peek(addr::PIR1) & !SSPIF;
    m.write(addr::PIR1, v);
}

/// Run to cycle `c - 1` and check SSPIF is still clear, then to `c` and
/// check it is set: the flag comes exactly at `c`.
fn sspif_exactly_at(m: &mut Mcu, c: u64) {
    let mut master = Master { t: 0 };
    master.at(m, c - 1);
    assert!(!sspif(m), "SSPIF before {c}");
    master.at(m, c);
    assert!(sspif(m), "SSPIF at {c}");
}

#[test]
fn seven_bit_write_address_ack_and_data() {
    let (mut m, mut bus) = slave(0x6, 0xA0, &[]);
    bus.start(&mut m);
    assert_eq!(stat(&m) & (S | P), S, "Start seen");
    let (ack, _, _) = bus.write(&mut m, 0xA0);
    assert!(ack);
    assert!(sspif(&m));
    assert_eq!(
        m.pin_driven(sda()),
        None,
        "ACK released at the 9th falling edge"
    );
    assert_eq!(stat(&m) & (BF | DA | RW), BF, "address: D/A = 0, R/W = 0");
    assert_eq!(m.read(addr::SSPBUF), 0xA0);
    assert_eq!(stat(&m) & BF, 0);
    clear_sspif(&mut m);
    let (ack, _, _) = bus.write(&mut m, 0x5C);
    assert!(ack);
    assert!(sspif(&m));
    assert_eq!(stat(&m) & (BF | DA), BF | DA, "data byte");
    assert_eq!(m.read(addr::SSPBUF), 0x5C);
    assert_eq!(m.pin_driven(scl()), None, "SEN = 0: no stretching");
    bus.stop(&mut m);
    assert_eq!(stat(&m) & (S | P), P);
}

#[test]
fn other_addresses_are_not_acknowledged() {
    let (mut m, mut bus) = slave(0x6, 0xA0, &[]);
    bus.start(&mut m);
    let (ack, _, _) = bus.write(&mut m, 0xB0);
    assert!(!ack);
    assert!(!sspif(&m));
    // Ignored until the next Start: a byte looking like the address is data.
    let (ack, _, _) = bus.write(&mut m, 0xA0);
    assert!(!ack);
    bus.restart(&mut m);
    let (ack, _, _) = bus.write(&mut m, 0xA1);
    assert!(ack, "after a Repeated Start the address matches");
}

#[test]
fn bf_still_set_gives_sspov_and_no_ack() {
    let (mut m, mut bus) = slave(0x6, 0xA0, &[]);
    bus.start(&mut m);
    assert!(bus.write(&mut m, 0xA0).0);
    // SSPBUF not read: BF = 1 at the next byte (Table 9-2).
    let (ack, _, _) = bus.write(&mut m, 0x11);
    assert!(!ack);
    assert_eq!(m.peek(addr::SSPCON) & SSPOV, SSPOV);
    assert_eq!(m.peek(addr::SSPBUF), 0xA0, "SSPBUF keeps the old byte");
    // BF = 0 with SSPOV = 1: loaded, still no ACK.
    m.read(addr::SSPBUF);
    let (ack, _, _) = bus.write(&mut m, 0x22);
    assert!(!ack);
    assert_eq!(m.peek(addr::SSPBUF), 0x22);
}

#[test]
fn read_address_holds_scl_until_ckp_and_shifts_sspbuf_out() {
    let (mut m, mut bus) = slave(0x6, 0xA0, &[]);
    bus.start(&mut m);
    let (ack, _, f9) = bus.write(&mut m, 0xA1);
    assert!(ack);
    assert!(sspif(&m));
    assert_eq!(stat(&m) & RW, RW);
    assert_eq!(m.peek(addr::SSPCON) & CKP, 0, "CKP cleared whatever SEN");
    assert_eq!(m.pin_driven(scl()), Some(false), "SCL held low from {f9}");
    m.read(addr::SSPBUF);
    clear_sspif(&mut m);
    // The slave keeps SCL low until CKP = 1, however long the master waits.
    bus.at(&mut m, f9 + 20);
    assert_eq!(m.pin_driven(scl()), Some(false));
    m.write(addr::SSPBUF, 0x96);
    assert_eq!(stat(&m) & BF, BF);
    assert_eq!(m.pin_driven(sda()), None, "bit 7 = 1 on SDA (released)");
    let c = m.peek(addr::SSPCON) | CKP;
    m.write(addr::SSPCON, c);
    assert_eq!(m.pin_driven(scl()), None, "CKP = 1 releases SCL at once");
    bus.t = m.cycle() + 1;
    let (v, f9) = bus.read(&mut m, true);
    assert_eq!(v, 0x96);
    assert_eq!(stat(&m) & BF, 0, "BF cleared after the 8th bit");
    assert!(sspif(&m), "SSPIF at {f9}");
    assert_eq!(m.peek(addr::SSPCON) & CKP, 0, "ACK: held for the next byte");
    // A second byte answered with not-ACK ends the transfer.
    clear_sspif(&mut m);
    m.write(addr::SSPBUF, 0x3C);
    let c = m.peek(addr::SSPCON) | CKP;
    m.write(addr::SSPCON, c);
    let (v, _) = bus.read(&mut m, false);
    assert_eq!(v, 0x3C);
    assert!(sspif(&m));
    assert_eq!(m.pin_driven(scl()), None, "not-ACK: SCL not held");
    assert_eq!(stat(&m) & RW, 0, "slave reset");
}

#[test]
fn wcol_when_sspbuf_is_written_while_a_byte_shifts() {
    let (mut m, mut bus) = slave(0x6, 0xA0, &[]);
    bus.start(&mut m);
    bus.write(&mut m, 0xA1);
    m.read(addr::SSPBUF);
    m.write(addr::SSPBUF, 0xF0);
    let c = m.peek(addr::SSPCON) | CKP;
    m.write(addr::SSPCON, c);
    bus.t = m.cycle() + 1;
    bus.bit(&mut m, None);
    m.write(addr::SSPBUF, 0x00);
    assert_eq!(m.peek(addr::SSPCON) & 0x80, 0x80, "WCOL");
    let mut v = 1u8; // the bit already read
    for _ in 0..7 {
        v = v << 1 | u8::from(bus.bit(&mut m, None).0);
    }
    assert_eq!(v, 0xF0, "the byte being shifted is unchanged");
}

#[test]
fn sen_stretches_the_clock_after_each_received_byte_while_bf_is_set() {
    let (mut m, mut bus) = slave(0x6, 0xA0, &[]);
    m.write(addr::SSPCON2, 0x01); // SEN
    bus.start(&mut m);
    let (ack, _, f9) = bus.write(&mut m, 0xA0);
    assert!(ack);
    assert_eq!(
        m.peek(addr::SSPCON) & CKP,
        0,
        "BF set at the 9th falling edge"
    );
    assert_eq!(m.pin_driven(scl()), Some(false), "held from {f9}");
    // Held however long the firmware takes to read and set CKP.
    bus.at(&mut m, f9 + 30);
    assert_eq!(m.pin_driven(scl()), Some(false));
    m.read(addr::SSPBUF);
    assert_eq!(
        m.pin_driven(scl()),
        Some(false),
        "reading alone does not release"
    );
    let c = m.peek(addr::SSPCON) | CKP;
    m.write(addr::SSPCON, c);
    assert_eq!(m.pin_driven(scl()), None);
    bus.t = m.cycle() + 1;
    // Reading SSPBUF before the 9th falling edge: no stretch.
    for i in (0..8).rev() {
        bus.bit(&mut m, Some(0x42u8 >> i & 1 != 0));
    }
    assert_eq!(m.read(addr::SSPBUF), 0x42);
    let (level, _) = bus.bit(&mut m, None);
    assert!(!level, "ACK");
    assert_eq!(m.peek(addr::SSPCON) & CKP, CKP);
    assert_eq!(m.pin_driven(scl()), None);
}

#[test]
fn ten_bit_address_with_ua_then_repeated_start_read() {
    // Address 334h: first byte 11110 11 0 = F6h, second 34h.
    let (mut m, mut bus) = slave(0x7, 0xF6, &[]);
    bus.start(&mut m);
    let (ack, _, f9) = bus.write(&mut m, 0xF6);
    assert!(ack);
    assert_eq!(stat(&m) & (UA | BF), UA | BF, "UA at {f9}");
    assert_eq!(m.pin_driven(scl()), Some(false), "held while UA = 1");
    m.read(addr::SSPBUF);
    m.write(addr::SSPADD, 0x34);
    assert_eq!(stat(&m) & UA, 0);
    assert_eq!(m.pin_driven(scl()), None, "SSPADD written: released");
    bus.t = m.cycle() + 1;
    let (ack, _, _) = bus.write(&mut m, 0x34);
    assert!(ack);
    assert_eq!(stat(&m) & UA, UA);
    m.read(addr::SSPBUF);
    m.write(addr::SSPADD, 0xF6);
    bus.t = m.cycle() + 1;
    assert!(bus.write(&mut m, 0x77).0);
    assert_eq!(m.read(addr::SSPBUF), 0x77);
    assert_eq!(stat(&m) & (UA | DA), DA, "data: no UA");
    bus.restart(&mut m);
    let (ack, _, _) = bus.write(&mut m, 0xF7);
    assert!(ack, "high byte with R/W = 1 after the full match");
    assert_eq!(stat(&m) & (UA | RW), RW);
    assert_eq!(m.pin_driven(scl()), Some(false), "transmitter: CKP = 0");
    m.read(addr::SSPBUF);
    m.write(addr::SSPBUF, 0x5A);
    let c = m.peek(addr::SSPCON) | CKP;
    m.write(addr::SSPCON, c);
    bus.t = m.cycle() + 1;
    assert_eq!(bus.read(&mut m, false).0, 0x5A);
    bus.stop(&mut m);
    // After a Stop the full match is forgotten: F7h alone is not answered.
    let (mut m, mut bus) = slave(0x7, 0xF6, &[]);
    bus.start(&mut m);
    assert!(!bus.write(&mut m, 0xF7).0);
    // A wrong low byte is not answered.
    bus.restart(&mut m);
    assert!(bus.write(&mut m, 0xF6).0);
    m.read(addr::SSPBUF);
    m.write(addr::SSPADD, 0x35);
    bus.t = m.cycle() + 1;
    assert!(!bus.write(&mut m, 0x34).0);
}

#[test]
fn general_call_needs_gcen() {
    let (mut m, mut bus) = slave(0x6, 0xA0, &[]);
    bus.start(&mut m);
    assert!(!bus.write(&mut m, 0x00).0);
    m.write(addr::SSPCON2, 0x80); // GCEN
    bus.restart(&mut m);
    assert!(bus.write(&mut m, 0x00).0);
    assert!(sspif(&m));
    assert_eq!(m.peek(addr::SSPBUF), 0x00);
    assert_eq!(stat(&m) & (RW | UA), 0);
}

#[test]
fn start_and_stop_interrupts_in_sspm_1110() {
    let (mut m, mut bus) = slave(0xE, 0xA0, &[]);
    let t = bus.t;
    bus.at(&mut m, t);
    bus.line(&mut m, sda(), true); // Start at cycle 10
    assert!(sspif(&m));
    assert_eq!(stat(&m) & S, S);
    clear_sspif(&mut m);
    bus.t += H;
    let t = bus.t;
    bus.at(&mut m, t);
    bus.line(&mut m, scl(), true);
    bus.stop(&mut m);
    assert!(sspif(&m));
    assert_eq!(stat(&m) & (S | P), P);
    // SSPM 0110: no flag at Start or Stop.
    let (mut m, mut bus) = slave(0x6, 0xA0, &[]);
    bus.start(&mut m);
    bus.stop(&mut m);
    assert!(!sspif(&m));
    assert_eq!(stat(&m) & P, P);
}

#[test]
fn sspif_is_set_at_the_ninth_falling_edge_exactly() {
    let (mut m, mut bus) = slave(0x6, 0xA0, &[]);
    bus.start(&mut m);
    let mut f8 = 0;
    for i in (0..8).rev() {
        f8 = bus.bit(&mut m, Some(0xA0u8 >> i & 1 != 0)).1;
    }
    // The ACK from the 8th falling edge (the bus master released SDA at
    // f8 + 1 in `bit`; the slave already holds it).
    bus.at(&mut m, f8);
    assert_eq!(
        m.pin_driven(sda()),
        Some(false),
        "ACK at the 8th falling edge"
    );
    // The master's 9th clock: release SDA, SCL high, SCL low at `fall`.
    let t = bus.t;
    bus.at(&mut m, t + 1);
    bus.line(&mut m, sda(), false);
    bus.t = t + H;
    bus.scl_high(&mut m);
    let fall = bus.t + H;
    m.schedule_pin_level(scl(), Some(false), fall);
    sspif_exactly_at(&mut m, fall);
    assert_eq!(
        m.pin_driven(sda()),
        None,
        "ACK released at the 9th falling edge"
    );
}

#[test]
fn an_address_match_wakes_the_chip_from_sleep() {
    let (mut m, mut bus) = slave(0x6, 0xA0, &[Insn::Sleep, Insn::Nop, Insn::Goto { k: 2 }]);
    m.set_external_inputs(true);
    m.write(addr::PIE1, SSPIF);
    m.write(addr::INTCON, 0x40);
    bus.start(&mut m);
    assert!(m.is_asleep());
    let (ack, _, f9) = bus.write(&mut m, 0xA0);
    assert!(ack, "the slave answers in SLEEP");
    assert!(sspif(&m));
    bus.at(&mut m, f9 + 2);
    assert!(!m.is_asleep(), "woken by SSPIF at {f9}");
}
