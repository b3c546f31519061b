//! On-chip peripherals and the SFR access paths that reach them.
//!
//! Each peripheral is one file: its state (a field of [`Peripherals`]),
//! its [`Peripheral`] impl — the SFRs it owns with their handlers, its
//! reset, its pin inputs — and its `Mcu` methods. One line of the
//! `peripherals!` registration below adds it to the chip. Every SFR of
//! [`crate::sfr::SFRS`] is owned by exactly one peripheral or the core
//! ([`Core`]): the ownership table [`OWNERS`] is built at compile time and
//! an SFR without an owner (or with two) is a build error, never a silent
//! default. The SFR accesses dispatch through that table to the owner's
//! handler: a table load and a `match` over the owners, no dynamic call.
//! Handlers that do nothing special default to plain storage with the
//! implemented and writable masks of [`crate::sfr::SFRS`].
//!
//! Peripherals are lazy: counters are computed from (base cycle, base
//! value) when read, and each peripheral schedules the next cycle at which
//! something visible happens (an overflow, a conversion end) as an
//! [`Event`]. The core's hot loop runs untouched until the earliest
//! scheduled cycle. A flag that appears a cycle after its cause needs no
//! event of its own: `Mcu::set_bits_at`.
//!
//! # Links between peripherals
//! A link is one peripheral's use of another's: a call of the other's `Mcu`
//! methods or a look at its state (`m.p.<other>`). Each [`Peripheral`]
//! impl declares the owners it links to in [`Peripheral::LINKS`]; the
//! table below is checked against those declarations, and the
//! declarations against the calls in the code (the tests of this module).
//! Not links: the core's services that every peripheral uses (`schedule`,
//! `cancel`, `raise_flag`, `update_irq`, `push_edge`) and this module's
//! dispatch (SFR access, events, reset, `periph_set_awake`).
//!
//! | owner | links to | for |
//! |---|---|---|
//! | core | comparator, wdt | a PIR2 write re-arms CMIF; CLRWDT and SLEEP clear the WDT, a wake-up waits for the OST and asks who can wake the chip |
//! | timer0 | ports, wdt | T0CKI pin configuration; the prescaler shared with the WDT (`wdt_option_changed`) |
//! | ports | ccp, comparator, mssp, timer0, timer1, usart | pin inputs: capture pins, comparator inputs and CVREF on RA2, SCK/SDA/SS, T0CKI, T1CKI/T1OSI, RX/CK |
//! | adc | ports | analog input voltages; the analog pin configuration (ADCON1) |
//! | timer1 | ccp | compare match and the special event reset (CCPR1/2, compare modes) |
//! | timer2 | ccp | PWM period start |
//! | ccp | adc, ports, timer1, timer2 | CCP2 special event starts a conversion; output pins; capture and compare on TMR1; PWM on TMR2 |
//! | usart | ports | RC6/RC7 levels and drivers |
//! | mssp | ports, timer2 | SCK/SDO/SDA/SCL drivers and levels; the SPI clock TMR2/2 |
//! | eeprom | — | |
//! | comparator | ports | input voltages, output pins, the analog pin configuration |
//! | wdt | comparator, mssp, power, usart | the wake-up sources a SLEEP can end by |
//! | power | comparator | the comparators follow the supply (brown-out) |
//! | psp | ports | the PORTD drivers and pins |
//!
//! | module | file | fidelity |
//! |---|---|---|
//! | interrupts (INTCON, PIR1/2, PIE1/2) | `mcu/interrupts.rs` (`update_irq`) | exact; every flag set by a modelled peripheral at its event cycle |
//! | ports A-E, RB0/INT, RB change | `ports.rs` | see its table |
//! | Timer0 | `timer0.rs` | see its table |
//! | Timer1 | `timer1.rs` | see its table |
//! | Timer2 | `timer2.rs` | see its table |
//! | CCP1/CCP2 | `ccp.rs` | see its table |
//! | A/D | `adc.rs` | see its table |
//! | data EEPROM, flash | `eeprom.rs` | see its table |
//! | WDT, SLEEP, OST | `wdt.rs` | see its table |
//! | USART (asynchronous, reception from the RX pin) | `usart.rs` | see its table |
//! | USART synchronous master and slave | `usart_sync.rs` | see its table |
//! | MSSP (SPI master and slave, I²C master) | `mssp.rs` | see its table |
//! | MSSP I²C slave (7/10-bit, GCEN, clock stretching) | `mssp_i2c_slave.rs` | see its table |
//! | comparators (CMCON) and voltage reference (CVRCON) | `comparator.rs` | see its table |
//! | parallel slave port (PSPMODE, IBF, OBF, IBOV, PSPIF) | `psp.rs` | see its table |
//! | brown-out reset, power-up timer, OST at power-on, PCON | `power.rs` | see its table |
//!
//! Lazy scheduling: no peripheral does anything per instruction. Each one
//! schedules the cycle of its next visible change as an [`Event`] (overflow,
//! match, PWM edge, bit boundary, conversion or write end); with every
//! peripheral idle the core's hot loop runs with no event pending except
//! the watchdog time-out (when WDTEN is set).

use crate::mcu::{Mcu, ResetKind};
use crate::sfr::{addr, SFRS};

/// How the core reaches an SFR, as its owner declares it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Path {
    /// An instruction's read is the stored value (no lazy counter, no side
    /// effect, storage always within the implemented bits): the core reads
    /// it from storage without the SFR path. Writes take the owner's
    /// [`Peripheral::write`]. (STATUS is not one: the hot loop keeps its
    /// flags outside the register, see `exec.rs`.)
    PlainRead,
    /// Reads and writes take the owner's handlers.
    Handled,
}

/// A peripheral (or the core) as the owner of SFRs. Every SFR of
/// [`crate::sfr::SFRS`] has exactly one owner: [`OWNERS`] is built from the
/// declarations at compile time, and an SFR with no owner, or with two, is
/// a build error. The handlers receive canonical addresses of their own
/// SFRs only. The defaults are plain storage with the SFR table's masks.
///
/// Cross-peripheral links are calls of the other peripheral's `Mcu`
/// methods or looks at its state, declared in [`Peripheral::LINKS`] (see
/// the module documentation).
pub(crate) trait Peripheral {
    /// The SFRs it owns (canonical addresses) and how the core reaches them.
    const SFRS: &'static [(u16, Path)];
    /// The owners whose `Mcu` methods or state this one's code uses (its
    /// links, the table of the module documentation).
    const LINKS: &'static [Owner] = &[];
    /// True when [`Peripheral::pins_changed`] must run after every
    /// re-derivation of the pin levels (a peripheral with pin inputs).
    const WATCHES_PINS: bool = false;
    /// An instruction's read (side effects allowed).
    fn read(m: &mut Mcu, a: u16) -> u8 {
        Self::peek(m, a)
    }
    /// A side-effect-free read: the value as it would read now.
    fn peek(m: &Mcu, a: u16) -> u8 {
        m.stored_sfr(a)
    }
    /// An instruction's write.
    fn write(m: &mut Mcu, a: u16, v: u8) {
        m.store_sfr(a, v);
    }
    /// A debugger's store (no side effect such as a jump or a start;
    /// dependent state follows).
    fn poke(m: &mut Mcu, a: u16, v: u8) {
        m.poke_plain(a, v);
    }
    /// Bring the peripheral's own state to its reset state (after the SFRs
    /// took their reset values). Called in registration order.
    fn reset(_m: &mut Mcu, _kind: ResetKind) {}
    /// Pin levels may have changed (`Mcu::port_config_changed`); `seen` is
    /// the cycle from which the chip's input logic sees them.
    fn pins_changed(_m: &mut Mcu, _seen: u64) {}
}

/// The SFRs of the core: INDF, PCL, STATUS, FSR, PCLATH and the interrupt
/// registers (`mcu/interrupts.rs`, `update_irq`).
pub(crate) struct Core;

impl Peripheral for Core {
    const SFRS: &'static [(u16, Path)] = &[
        (addr::INDF, Path::Handled),
        (addr::PCL, Path::Handled),
        (addr::STATUS, Path::Handled),
        (addr::FSR, Path::PlainRead),
        (addr::PCLATH, Path::PlainRead),
        (addr::INTCON, Path::PlainRead),
        (addr::PIR1, Path::PlainRead),
        (addr::PIR2, Path::PlainRead),
        (addr::PIE1, Path::PlainRead),
        (addr::PIE2, Path::PlainRead),
    ];
    const LINKS: &'static [Owner] = &[Owner::comparator, Owner::wdt];
    fn peek(m: &Mcu, a: u16) -> u8 {
        match a {
            addr::PCL => (m.pc & 0xFF) as u8,
            _ => m.stored_sfr(a),
        }
    }
    fn write(m: &mut Mcu, a: u16, v: u8) {
        let now = m.cycle;
        match a {
            addr::PCL => {
                m.regs[a as usize] = v;
                m.pcl_write(v);
            }
            addr::STATUS => {
                let st = &mut m.regs[a as usize];
                *st = (*st & 0x18) | (v & 0xE7);
            }
            addr::INTCON | addr::PIR1 | addr::PIR2 | addr::PIE1 | addr::PIE2 => {
                m.store_sfr(a, v);
                if a == addr::PIR2 {
                    // Link: clearing CMIF re-arms the comparators' mismatch.
                    m.cmp_pir2_written(now + 1);
                }
                m.update_irq(now + 1);
            }
            _ => m.store_sfr(a, v),
        }
    }
    fn poke(m: &mut Mcu, a: u16, v: u8) {
        match a {
            addr::PCL => m.regs[a as usize] = v,
            _ => m.poke_plain(a, v),
        }
    }
}

/// Registers the on-chip peripherals: `module: state type`, one line each,
/// in reset order. The line declares the module, adds the state to
/// [`Peripherals`] and the module's [`Peripheral`] impl (on the state type)
/// to the SFR ownership table and to the dispatch of [`Mcu::read_sfr`],
/// [`Mcu::peek_sfr`], [`Mcu::write_sfr`], [`Mcu::poke_sfr`], the reset and
/// the pin-change notification.
macro_rules! peripherals {
    ($($(#[$doc:meta])* $m:ident: $ty:ty,)*) => {
        $(pub(crate) mod $m;)*

        /// The state of all on-chip peripherals.
        #[derive(Clone, Debug, Default)]
        pub(crate) struct Peripherals {
            $($(#[$doc])* pub(crate) $m: $ty,)*
        }

        /// The owner of an SFR: the core or a registered peripheral.
        #[allow(non_camel_case_types)]
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub(crate) enum Owner {
            /// Not an SFR.
            none,
            core,
            $($m,)*
        }

        /// Every owner with its declaration, for the ownership table.
        const DECLARED: &[(Owner, &[(u16, Path)])] = &[
            (Owner::core, <Core as Peripheral>::SFRS),
            $((Owner::$m, <$ty as Peripheral>::SFRS),)*
        ];

        /// Every owner with the owners it links to.
        const LINKED: &[(Owner, &[Owner])] = &[
            (Owner::core, <Core as Peripheral>::LINKS),
            $((Owner::$m, <$ty as Peripheral>::LINKS),)*
        ];

        impl Mcu {
            /// An instruction's read of the SFR at canonical address `a`.
            pub(crate) fn read_sfr(&mut self, a: u16) -> u8 {
                match OWNERS[(a & 0x1FF) as usize] {
                    Owner::core => <Core as Peripheral>::read(self, a),
                    $(Owner::$m => <$ty as Peripheral>::read(self, a),)*
                    Owner::none => 0,
                }
            }

            /// A side-effect-free read of the SFR at canonical address `a`.
            pub(crate) fn peek_sfr(&self, a: u16) -> u8 {
                match OWNERS[(a & 0x1FF) as usize] {
                    Owner::core => <Core as Peripheral>::peek(self, a),
                    $(Owner::$m => <$ty as Peripheral>::peek(self, a),)*
                    Owner::none => 0,
                }
            }

            fn write_sfr_now(&mut self, a: u16, v: u8) {
                if !keeps_analog_inputs(a) {
                    self.analog_inputs_changed();
                }
                match OWNERS[(a & 0x1FF) as usize] {
                    Owner::core => <Core as Peripheral>::write(self, a, v),
                    $(Owner::$m => <$ty as Peripheral>::write(self, a, v),)*
                    Owner::none => {}
                }
            }

            /// A debugger's store into an SFR: the value lands in the
            /// storage slot, dependent state (pins, interrupt line, timer
            /// bases) follows, no side effect such as a jump, a prescaler
            /// clear or a conversion start.
            pub(crate) fn poke_sfr(&mut self, a: u16, v: u8) {
                self.analog_inputs_changed();
                match OWNERS[(a & 0x1FF) as usize] {
                    Owner::core => <Core as Peripheral>::poke(self, a, v),
                    $(Owner::$m => <$ty as Peripheral>::poke(self, a, v),)*
                    Owner::none => {}
                }
            }

            fn reset_peripherals(&mut self, kind: ResetKind) {
                $(<$ty as Peripheral>::reset(self, kind);)*
            }

            /// Tell the peripherals with pin inputs
            /// ([`Peripheral::WATCHES_PINS`]) that levels may have changed.
            #[inline(always)]
            pub(crate) fn pins_changed(&mut self, seen: u64) {
                $(if <$ty as Peripheral>::WATCHES_PINS {
                    <$ty as Peripheral>::pins_changed(self, seen);
                })*
            }
        }
    };
}

peripherals! {
    timer0: timer0::Timer0,
    ports: ports::Ports,
    adc: adc::Adc,
    timer1: timer1::Timer1,
    timer2: timer2::Timer2,
    ccp: [ccp::Ccp; 2],
    usart: usart::Usart,
    mssp: mssp::Mssp,
    eeprom: eeprom::Eeprom,
    comparator: comparator::Comparators,
    wdt: wdt::Wdt,
    power: power::Power,
    psp: psp::Psp,
}

/// Declares [`Event`] with its list [`Event::ALL`] and [`EVENT_COUNT`],
/// from one list of variants: a new event is one line here and its arm in
/// [`Mcu::service_event`].
macro_rules! events {
    ($($(#[$doc:meta])* $e:ident,)*) => {
        /// Scheduled work of a peripheral, one deadline each
        /// (`Mcu::schedule`); of two due at the same cycle, the one listed
        /// first is serviced first (`Mcu::service_due_events`).
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub(crate) enum Event {
            $($(#[$doc])* $e,)*
        }

        impl Event {
            /// Every event, in declaration order (`ALL[e as usize] == e`).
            pub(crate) const ALL: [Event; EVENT_COUNT] = [$(Event::$e,)*];
        }

        /// Number of [`Event`] kinds.
        pub(crate) const EVENT_COUNT: usize = [$(Event::$e,)*].len();
    };
}

events! {
    /// A core stall (program memory read/write) at an instruction boundary.
    CoreStall,
    /// TMR0 wraps from 0xFF to 0x00.
    Timer0Overflow,
    /// TMR1 wraps from 0xFFFF to 0x0000.
    Timer1Overflow,
    /// TMR1 increments into CCPR1 (compare modes).
    Ccp1Match,
    /// TMR1 increments into CCPR2 (compare modes).
    Ccp2Match,
    /// TMR2 is cleared by the PR2 match (PWM period start, postscaler).
    Timer2Match,
    /// The CCP1 PWM output falls.
    Pwm1Fall,
    /// The CCP2 PWM output falls.
    Pwm2Fall,
    /// The A/D conversion completes.
    AdcDone,
    /// A data EEPROM write completes.
    EepromDone,
    /// A USART transmit bit boundary.
    UsartTx,
    /// The USART receiver decides the next bit of the frame on RC7.
    UsartRx,
    /// The line driver of `Mcu::usart_inject` changes RC7 (a bit boundary).
    UsartLine,
    /// A board drive queued by `Mcu::schedule_pin_level` is due.
    PinDrive,
    /// The synchronous USART's TSR load or master clock edge (after board
    /// drives of the same cycle, so a sample sees them).
    UsartSync,
    /// SFR bits set a cycle or more after their cause are due
    /// (`Mcu::set_bits_at`).
    Deferred,
    /// The MSSP's next clock edge or BRG time-out (after board drives of
    /// the same cycle, so a sample sees them).
    Mssp,
    /// The watchdog times out.
    Watchdog,
    /// The oscillator start-up timer ends after a wake-up.
    OscStartup,
    /// Brown-out (TBOR elapsed) or the end of the start-up timers.
    PowerUp,
}

/// The owner of every canonical SFR address, from the declarations; a
/// build error names the first SFR without an owner or with two.
pub(crate) static OWNERS: [Owner; 512] = owner_table();

const fn owner_table() -> [Owner; 512] {
    let mut t = [Owner::none; 512];
    let mut i = 0;
    while i < DECLARED.len() {
        let (owner, regs) = DECLARED[i];
        let mut j = 0;
        while j < regs.len() {
            let a = regs[j].0 as usize;
            if !matches!(t[a], Owner::none) {
                panic!("an SFR is declared by two peripherals");
            }
            t[a] = owner;
            j += 1;
        }
        i += 1;
    }
    let mut k = 0;
    while k < SFRS.len() {
        let s = &SFRS[k];
        if matches!(t[s.addrs[0] as usize], Owner::none) {
            panic!("{}", s.name); // an SFR of the table that no peripheral declares
        }
        k += 1;
    }
    let mut a = 0;
    while a < 512 {
        if !matches!(t[a], Owner::none) && !is_canonical_sfr(a as u16) {
            panic!("a peripheral declares an address that is no SFR's canonical address");
        }
        a += 1;
    }
    t
}

const fn is_canonical_sfr(a: u16) -> bool {
    let mut k = 0;
    while k < SFRS.len() {
        if SFRS[k].addrs[0] == a {
            return true;
        }
        k += 1;
    }
    false
}

// The link declarations hold at build time: no owner links to itself or
// to `none`, none names an owner twice.
const _: () = check_links();

const fn check_links() {
    let mut i = 0;
    while i < LINKED.len() {
        let (owner, links) = LINKED[i];
        let mut j = 0;
        while j < links.len() {
            let l = links[j] as u8;
            if l == owner as u8 || l == Owner::none as u8 {
                panic!("a peripheral declares a link to itself or to no owner");
            }
            let mut k = j + 1;
            while k < links.len() {
                if links[k] as u8 == l {
                    panic!("a peripheral declares a link twice");
                }
                k += 1;
            }
            j += 1;
        }
        i += 1;
    }
}

/// SFRs whose instruction writes change no pin level or voltage, no
/// analog configuration and no reference (ADCON0 itself, PCLATH and the
/// interrupt flags and enables): the A/D converter's sampled inputs stay
/// valid across them (`adc.rs`, `Inputs`); every other SFR write
/// invalidates them.
fn keeps_analog_inputs(a: u16) -> bool {
    matches!(
        a,
        addr::ADCON0
            | addr::PCLATH
            | addr::INTCON
            | addr::PIR1
            | addr::PIR2
            | addr::PIE1
            | addr::PIE2
    )
}

/// SFRs declared [`Path::PlainRead`] by their owner, by canonical address.
static PLAIN_READ: [bool; 512] = plain_table();

const fn plain_table() -> [bool; 512] {
    let mut t = [false; 512];
    let mut i = 0;
    while i < DECLARED.len() {
        let regs = DECLARED[i].1;
        let mut j = 0;
        while j < regs.len() {
            t[regs[j].0 as usize] = matches!(regs[j].1, Path::PlainRead);
            j += 1;
        }
        i += 1;
    }
    t
}

/// Implemented and writable masks by canonical address, from the SFR table.
static MASKS: [(u8, u8); 512] = mask_table();

const fn mask_table() -> [(u8, u8); 512] {
    let mut m = [(0u8, 0u8); 512];
    let mut k = 0;
    while k < SFRS.len() {
        let s = &SFRS[k];
        m[s.addrs[0] as usize] = (s.implemented, s.writable);
        k += 1;
    }
    m
}

/// Implemented bits of the SFR at canonical address `a`.
pub(crate) fn implemented(a: u16) -> u8 {
    MASKS[(a & 0x1FF) as usize].0
}

/// Writable bits of the SFR at canonical address `a`.
pub(crate) fn writable(a: u16) -> u8 {
    MASKS[(a & 0x1FF) as usize].1
}

/// SFRs whose instruction read is exactly their stored value
/// ([`Path::PlainRead`] in their owner's declaration): the core reads these
/// without the SFR path.
pub(crate) fn read_is_plain(a: u16) -> bool {
    PLAIN_READ[(a & 0x1FF) as usize]
}

impl Mcu {
    /// The stored value of an SFR within its implemented bits.
    pub(crate) fn stored_sfr(&self, a: u16) -> u8 {
        self.regs[a as usize] & implemented(a)
    }

    /// A pin level or voltage, the port configuration, VDD or an SFR may
    /// have changed: what a peripheral sampled from them before is stale
    /// (the A/D converter's inputs, `adc.rs`). The one hook the ports, the
    /// power supply and the SFR path call, so none of them links to `adc`.
    #[inline(always)]
    pub(crate) fn analog_inputs_changed(&mut self) {
        self.adc_inputs_changed();
    }

    /// Plain masked store into an SFR's slot.
    pub(crate) fn store_sfr(&mut self, a: u16, v: u8) {
        let m = writable(a);
        let r = &mut self.regs[a as usize];
        *r = (*r & !m) | (v & m);
    }

    /// The default debugger store: the implemented bits land in the slot,
    /// pins and the interrupt line follow.
    pub(crate) fn poke_plain(&mut self, a: u16, v: u8) {
        self.regs[a as usize] = v & implemented(a);
        self.port_config_changed();
        self.update_irq(self.cycle);
    }

    /// An instruction's write of `v` to the SFR at canonical address `a`.
    ///
    /// The write lands at Q4 of the instruction's cycle, so a pin it changes
    /// is sampled by the chip's own inputs (INT, RB change, CCP capture) at
    /// the next Q1 (DS39582 Fig. 14-11): the flags those inputs raise are
    /// visible one cycle later than the write, like a software write of the
    /// flag itself (`ports.rs`, `Ports::own_write`).
    pub(crate) fn write_sfr(&mut self, a: u16, v: u8) {
        self.p.ports.own_write = true;
        self.write_sfr_now(a, v);
        self.p.ports.own_write = false;
    }

    /// Bring every peripheral to its reset state.
    pub(crate) fn periph_reset(&mut self, kind: ResetKind) {
        self.deferred.clear();
        self.reset_peripherals(kind);
        self.port_config_changed();
        // The board's queued drives are outside the chip: they survive.
        if let Some(&(at, _)) = self.p.ports.queue.keys().next() {
            self.schedule(Event::PinDrive, at);
        }
    }

    /// Set `mask` in the SFR at canonical address `reg` at cycle `at`, with
    /// the interrupt line following from `at` (at once when `at` is not
    /// later than now): for a flag that the datasheet sets a cycle or more
    /// after its cause (the PSP's IBF and PSPIF, `psp.rs`). A reset drops
    /// the bits not yet set.
    pub(crate) fn set_bits_at(&mut self, reg: u16, mask: u8, at: u64) {
        if at <= self.cycle {
            self.raise_flag(reg, mask, at);
            return;
        }
        self.deferred.push((at, reg, mask));
        let first = self.deferred.iter().map(|d| d.0).min().unwrap_or(at);
        self.schedule(Event::Deferred, first);
    }

    /// The `Event::Deferred` handler: set the bits due by now, in the
    /// order they were deferred, and schedule the next.
    fn deferred_event(&mut self) {
        let now = self.cycle;
        let mut due = Vec::new();
        self.deferred.retain(|&(at, reg, mask)| {
            let d = at <= now;
            if d {
                due.push((at, reg, mask));
            }
            !d
        });
        for (at, reg, mask) in due {
            self.raise_flag(reg, mask, at);
        }
        if let Some(first) = self.deferred.iter().map(|d| d.0).min() {
            self.schedule(Event::Deferred, first);
        }
    }

    /// Pull MCLR low and release it: an MCLR reset (DS39582 §14.3); while
    /// asleep it is the "MCLR during SLEEP" kind (TO = 1, PD = 0).
    pub fn mclr_reset(&mut self) {
        let kind = if self.asleep {
            ResetKind::MclrSleep
        } else {
            ResetKind::Mclr
        };
        self.reset(kind);
        self.recompute_next_event();
    }

    /// Before a reset: copy lazily computed counters into their register
    /// slots, so the registers an MCLR/WDT reset keeps hold current values.
    pub(crate) fn periph_sync_regs(&mut self) {
        self.regs[addr::TMR0 as usize] = self.tmr0_value();
        self.sync_tmr1_regs();
    }

    /// Entering (`awake` = false) or leaving SLEEP: clocks derived from
    /// Fosc stop or resume.
    pub(crate) fn periph_set_awake(&mut self, awake: bool) {
        self.tmr0_set_awake(awake);
        self.tmr1_config();
        self.tmr2_before_change();
        self.tmr2_after_change(false);
        self.pwm_set_awake(awake);
        if !awake
            && self.deadlines[Event::AdcDone as usize] != u64::MAX
            && self.adc_tad_tosc().is_some()
        {
            // §11.7: without the RC clock SLEEP aborts the conversion.
            self.cancel(Event::AdcDone);
            self.regs[addr::ADCON0 as usize] &= !0x04;
        }
    }

    /// Handle a due event that was scheduled for cycle `at`.
    #[inline(always)]
    pub(crate) fn service_event(&mut self, e: Event, at: u64) {
        match e {
            Event::CoreStall => self.ee_stall(at),
            Event::Timer0Overflow => self.tmr0_overflow(at),
            Event::Timer1Overflow => self.tmr1_overflow(at),
            Event::Ccp1Match => self.ccp_match(0, at),
            Event::Ccp2Match => self.ccp_match(1, at),
            Event::Timer2Match => self.tmr2_match(at),
            Event::Pwm1Fall => self.pwm_fall(0, at),
            Event::Pwm2Fall => self.pwm_fall(1, at),
            Event::AdcDone => self.adc_done(at),
            Event::EepromDone => self.ee_write_done(at),
            Event::UsartTx => self.usart_tx_event(at),
            Event::UsartRx => self.usart_rx_event(at),
            Event::UsartLine => self.usart_line_event(at),
            Event::PinDrive => self.pin_drive_event(),
            Event::UsartSync => self.usart_sync_event(at),
            Event::Deferred => self.deferred_event(),
            Event::Mssp => self.mssp_event(at),
            Event::Watchdog => self.wdt_timeout(at),
            Event::OscStartup => self.ost_end(),
            Event::PowerUp => self.power_event(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::image::Image;
    use crate::mcu::McuOptions;
    use std::collections::{BTreeMap, BTreeSet};

    /// Every SFR of the table has its owner (the build checks it; this
    /// shows the table the dispatch uses), and ownership moves with the
    /// declarations: the PSP took PORTD and TRISE from the port model.
    #[test]
    fn every_sfr_has_the_owner_that_declares_it() {
        for s in SFRS {
            assert_ne!(OWNERS[s.addrs[0] as usize], Owner::none, "{}", s.name);
        }
        assert_eq!(OWNERS[addr::PORTD as usize], Owner::psp);
        assert_eq!(OWNERS[addr::TRISE as usize], Owner::psp);
        assert_eq!(OWNERS[addr::TRISD as usize], Owner::ports);
        assert_eq!(OWNERS[addr::PIR2 as usize], Owner::core);
        assert_eq!(OWNERS[addr::OPTION_REG as usize], Owner::timer0);
        let owned = OWNERS.iter().filter(|&&o| o != Owner::none).count();
        assert_eq!(owned, SFRS.len());
    }

    /// The core reads the SFRs of `read_is_plain` straight from storage, so
    /// their storage must stay within the implemented bits, as
    /// `peek_sfr` would mask them: after software writes all ones and after
    /// the chip runs with every writable bit set.
    #[test]
    fn plain_read_sfrs_keep_storage_within_implemented_bits() {
        let plain: Vec<u16> = SFRS
            .iter()
            .map(|s| s.addrs[0])
            .filter(|&a| read_is_plain(a))
            .collect();
        assert!(plain.len() >= 20);
        for &value in &[0xFFu8, 0x55, 0xAA] {
            let mut m = Mcu::new(&Image::default(), McuOptions::default());
            for &a in &plain {
                m.write(a, value);
            }
            m.run_until(100_000);
            for &a in &plain {
                let stored = m.regs[a as usize];
                assert_eq!(stored & !implemented(a), 0, "{a:03X} holds {stored:02X}");
            }
        }
    }

    /// The links table of the module documentation lists exactly the
    /// declared [`Peripheral::LINKS`], owner by owner.
    #[test]
    fn links_table_matches_the_declarations() {
        let doc = include_str!("mod.rs");
        let mut table = BTreeMap::new();
        let rows = doc
            .lines()
            .skip_while(|l| !l.starts_with("//! | owner | links to |"))
            .skip(2)
            .take_while(|l| l.starts_with("//! | "));
        for row in rows {
            let cells: Vec<&str> = row.split('|').map(str::trim).collect();
            let links: BTreeSet<String> = cells[2]
                .split(", ")
                .filter(|l| *l != "—")
                .map(String::from)
                .collect();
            table.insert(cells[1].to_string(), links);
        }
        let declared: BTreeMap<String, BTreeSet<String>> = LINKED
            .iter()
            .map(|(o, ls)| {
                (
                    format!("{o:?}"),
                    ls.iter().map(|l| format!("{l:?}")).collect(),
                )
            })
            .collect();
        assert_eq!(table, declared);
    }

    /// The declared links are the ones the code has: the owners whose
    /// `Mcu` methods (a name defined in one owner's files only) a
    /// peripheral's files call, or whose state (`.p.<owner>`) they use.
    /// A peripheral's files are `<name>.rs` and `<name>_*.rs`; the core's
    /// are its impl in this file and `mcu/`. The core as a target is no
    /// link (its services are for all), nor this file's dispatch.
    #[test]
    fn declared_links_are_the_ones_in_the_code() {
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
        let code = |path: &std::path::Path| {
            let text = std::fs::read_to_string(path).unwrap();
            let end = text.find("#[cfg(test)]").unwrap_or(text.len());
            text[..end].to_string()
        };
        let mut files: BTreeMap<String, String> = BTreeMap::new();
        for e in std::fs::read_dir(dir.join("periph")).unwrap() {
            let path = e.unwrap().path();
            let stem = path.file_stem().unwrap().to_str().unwrap().to_string();
            if stem == "mod" || path.extension().is_none_or(|x| x != "rs") {
                continue;
            }
            let owner = LINKED
                .iter()
                .map(|(o, _)| format!("{o:?}"))
                .find(|o| stem == *o || stem.starts_with(&format!("{o}_")))
                .unwrap_or_else(|| panic!("periph/{stem}.rs belongs to no registered peripheral"));
            files.entry(owner).or_default().push_str(&code(&path));
        }
        let hub = code(&dir.join("periph/mod.rs"));
        let core_impl = &hub[hub.find("impl Peripheral for Core").unwrap()..];
        let mut core = core_impl[..core_impl.find("\n}\n").unwrap()].to_string();
        for e in std::fs::read_dir(dir.join("mcu")).unwrap() {
            core.push_str(&code(&e.unwrap().path()));
        }
        files.insert("core".into(), core);
        // Words that follow `fn ` / `.` and precede `(` in `text`.
        let idents = |text: &str, before: &str, after: &str| -> Vec<String> {
            let mut out = Vec::new();
            for (i, _) in text.match_indices(before) {
                let rest = &text[i + before.len()..];
                let n = rest
                    .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                    .unwrap_or(rest.len());
                if n > 0 && rest[n..].starts_with(after) {
                    out.push(rest[..n].to_string());
                }
            }
            out
        };
        let hub_fns: BTreeSet<String> = idents(&hub, "fn ", "").into_iter().collect();
        let mut defined: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        for (owner, text) in &files {
            for f in idents(text, "fn ", "") {
                defined.entry(f).or_default().insert(owner.clone());
            }
        }
        for (owner, declared) in LINKED {
            let owner = format!("{owner:?}");
            let text = &files[&owner];
            let mut used = BTreeSet::new();
            for call in idents(text, ".", "(") {
                if let Some(by) = defined.get(&call) {
                    if by.len() == 1 && !hub_fns.contains(&call) {
                        used.insert(by.first().unwrap().clone());
                    }
                }
            }
            used.extend(idents(text, ".p.", ""));
            used.remove(&owner);
            used.remove("core");
            let declared: BTreeSet<String> = declared.iter().map(|l| format!("{l:?}")).collect();
            assert_eq!(used, declared, "links of {owner}");
        }
    }
}
