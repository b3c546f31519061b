//! The 10-bit A/D converter (DS39582 §11).
//!
//! | behaviour | fidelity |
//! |---|---|
//! | ADCON0 (ADCS1:0, CHS2:0, GO/DONE, ADON), ADCON1 (ADFM, ADCS2, PCFG3:0) | exact |
//! | TAD = 2, 4, 8, 16, 32, 64 Tosc, or the internal RC (typ. 4 µs, DS39582 param. 130) | exact for Tosc clocks; RC uses the typical 4 µs |
//! | conversion of 12 TAD from the cycle after GO is set; GO/DONE cleared, ADRESH:ADRESL loaded, ADIF set in the same cycle | exact at instruction-cycle resolution |
//! | RC clock: one Tcy added before the A/D clock starts (param. 134 TGO, note: "this allows the SLEEP instruction to be executed") | exact |
//! | GO cleared by software during a conversion: aborted, no result, no ADIF | exact |
//! | result = floor((Vin - Vref-) * 1024 / (Vref+ - Vref-)) clamped to 0..1023, ADFM justification | ideal converter: no offset, gain or linearity error |
//! | input sampled at the end of acquisition (the GO cycle) | exact; the hold capacitor's charging is reduced to the Tacq check below |
//! | Tacq check: warning when GO comes less than 19.72 µs (DS39582 Eq. 11-1, 50 °C) after a channel change or ADON | modelled as a warning only |
//! | TAD below 1.6 µs (param. 130): warning | exact |
//! | an output pin converts its output level (VDD or 0 V) | as the datasheet says (gpsim converts 0) |
//! | conversion in SLEEP with the RC clock, wake-up by ADIF | exact; with a Tosc clock SLEEP aborts the conversion (GO cleared, no ADIF, ADON stays set) as §11.7 says |

use crate::mcu::{Mcu, ResetKind, Warning};
use crate::periph::{Event, Owner, Path, Peripheral};
use crate::pins::{Pin, Port};
use crate::sfr::addr;

/// A/D state besides the SFRs.
#[derive(Clone, Debug, Default)]
pub(crate) struct Adc {
    /// The input voltage sampled when the running conversion started.
    sample: f64,
    /// The conversion's reference voltages.
    vref: (f64, f64),
    /// Cycle from which the current channel has been connected (ADON or
    /// CHS change).
    acquiring_since: u64,
    /// The running conversion's channel.
    channel: u8,
    /// What a start takes from the clock and ADCS2:ADCS0.
    timing: Timing,
    /// What a start takes from the pins, ADCON1 and VDD.
    inputs: Inputs,
}

/// The input voltage and the references a conversion start sampled, kept
/// while nothing they depend on changes: valid from that start until the
/// next pin or port change (`port_config_changed`), board voltage, supply
/// voltage, SFR write (but of ADCON0, PCLATH and the interrupt registers:
/// `keeps_analog_inputs`), debugger store or reset
/// ([`Mcu::adc_inputs_changed`]); a start on another channel samples
/// afresh. Also the result of the last conversion, by the exact sample and
/// references it came from. Its rendering is constant, like [`Timing`]'s.
#[derive(Clone, Copy, Default)]
struct Inputs {
    /// `channel`, `sample` and `vref` are what a start would sample now.
    valid: bool,
    channel: u8,
    sample: f64,
    vref: (f64, f64),
    /// The bits of (sample, Vref+, Vref-) of the last completed
    /// conversion, and its 10-bit result.
    result: Option<([u64; 3], u16)>,
}

impl std::fmt::Debug for Inputs {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Inputs(cache)")
    }
}

/// What a conversion start needs from the clock and the A/D clock select:
/// a cache, filled by the first GO after either changed
/// ([`Mcu::adc_timing`]). Its rendering is constant, so two chips that
/// differ only in it render (and fingerprint) alike.
#[derive(Clone, Copy, Default)]
struct Timing {
    /// [`timing_key`] of the clock and ADCS2:ADCS0 the rest holds for; 0
    /// (no key) before the first.
    key: u64,
    /// Tacq (DS39582 Eq. 11-1) in instruction cycles.
    tacq: u64,
    /// TAD in ns when below 1.6 µs (param. 130), else `None`.
    tad_short: Option<u32>,
    /// Cycles from GO to the result: 12 TAD, after one Tcy with the RC clock.
    cycles: u64,
}

impl std::fmt::Debug for Timing {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Timing(cache)")
    }
}

/// The timing cache's key for a clock and ADCS2:ADCS0 (never 0).
fn timing_key(clock_hz: u32, adcs: u8) -> u64 {
    (u64::from(clock_hz) << 8 | u64::from(adcs)) + 1
}

/// One completed conversion (the event trace's `adc` line).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdcConversion {
    /// Cycle at which the result was loaded.
    pub cycle: u64,
    /// Channel (AN0-AN7).
    pub channel: u8,
    /// Input voltage sampled at GO.
    pub volts: f64,
    /// The 10-bit result.
    pub result: u16,
}

/// The RC oscillator's typical TAD in nanoseconds (DS39582 param. 130).
pub const RC_TAD_NS: u64 = 4_000;
/// Minimum acquisition time in nanoseconds (DS39582 §11.1, Eq. 11-1).
pub const TACQ_NS: u64 = 19_720;

/// The pin of analog channel `ch` (AN0-AN7).
pub(crate) fn channel_pin(ch: u8) -> Pin {
    match ch & 7 {
        0..=3 => Pin {
            port: Port::A,
            bit: ch & 7,
        },
        4 => Pin {
            port: Port::A,
            bit: 5,
        },
        n => Pin {
            port: Port::E,
            bit: n - 5,
        },
    }
}

impl Mcu {
    /// TAD in Tosc periods for ADCS2:ADCS1:ADCS0, or `None` for the RC clock.
    pub(crate) fn adc_tad_tosc(&self) -> Option<u64> {
        match self.adcs() {
            0b000 => Some(2),
            0b001 => Some(8),
            0b010 => Some(32),
            0b100 => Some(4),
            0b101 => Some(16),
            0b110 => Some(64),
            _ => None,
        }
    }

    /// ADCS2:ADCS1:ADCS0 (ADCON1 bit 6, ADCON0 bits 7:6).
    fn adcs(&self) -> u8 {
        (self.regs[addr::ADCON0 as usize] >> 6) | ((self.regs[addr::ADCON1 as usize] & 0x40) >> 4)
    }

    /// The conversion timing for the present clock and ADCS2:ADCS0, from
    /// the cache when it holds them.
    #[inline(always)]
    fn adc_timing(&mut self) -> &Timing {
        let key = timing_key(self.options.clock_hz, self.adcs());
        if self.p.adc.timing.key != key {
            self.adc_timing_fill(key);
        }
        &self.p.adc.timing
    }

    /// Fill the timing cache for `key` (the clock and ADCS2:ADCS0 changed).
    #[cold]
    #[inline(never)]
    fn adc_timing_fill(&mut self, key: u64) {
        let tad = self.adc_tad_tosc();
        let tad_ns = match tad {
            Some(t) => (t * 1_000_000_000 / self.options.clock_hz as u64) as u32,
            None => RC_TAD_NS as u32,
        };
        self.p.adc.timing = Timing {
            key,
            tacq: (TACQ_NS * self.cycles_per_second()).div_ceil(1_000_000_000),
            tad_short: (tad_ns < 1_600).then_some(tad_ns),
            // Param. 134: with the RC clock one Tcy passes before the
            // A/D clock starts.
            cycles: u64::from(tad.is_none()) + self.conversion_cycles(tad),
        };
    }

    /// Instruction cycles of one 12-TAD conversion with TAD = `tad`
    /// ([`Mcu::adc_tad_tosc`]).
    fn conversion_cycles(&self, tad: Option<u64>) -> u64 {
        match tad {
            Some(tosc) => 12 * tosc / 4,
            None => {
                let cps = self.cycles_per_second();
                (12 * RC_TAD_NS * cps).div_ceil(1_000_000_000)
            }
        }
    }

    fn adc_vrefs(&self) -> (f64, f64) {
        let pcfg = self.regs[addr::ADCON1 as usize] & 0x0F;
        let vdd = self.options.vdd;
        let ext_plus = matches!(
            pcfg,
            0b0001 | 0b0011 | 0b0101 | 0b1000 | 0b1010..=0b1101 | 0b1111
        );
        let ext_minus = matches!(pcfg, 0b1000 | 0b1011..=0b1101 | 0b1111);
        let plus = if ext_plus {
            self.pin_voltage(channel_pin(3))
        } else {
            vdd
        };
        let minus = if ext_minus {
            self.pin_voltage(channel_pin(2))
        } else {
            0.0
        };
        (plus, minus)
    }

    /// An instruction writes ADCON0.
    pub(crate) fn adcon0_write(&mut self, v: u8) {
        let now = self.cycle;
        let old = self.regs[addr::ADCON0 as usize];
        self.store_sfr(addr::ADCON0, v);
        let new = self.regs[addr::ADCON0 as usize];
        let adon = new & 1 != 0;
        if (adon && old & 1 == 0) || (new ^ old) & 0x38 != 0 {
            self.p.adc.acquiring_since = now;
        }
        let go_was = old & 0x04 != 0;
        let go = new & 0x04 != 0;
        if go && !go_was && adon {
            self.adc_start(now);
        } else if !go && go_was {
            self.cancel(Event::AdcDone); // aborted by software
        } else if go && !adon {
            // GO with the module off does nothing; the bit stays as written.
            self.cancel(Event::AdcDone);
        }
    }

    /// GO set with ADON: check the acquisition time and TAD (warnings),
    /// sample the input and the references, schedule the result.
    ///
    /// The common case inline, with no call: timing and inputs cached, TAD
    /// long enough, and no Tacq warning to record (acquired long enough,
    /// or the warning log full: a count); else [`Mcu::adc_start_checked`].
    #[inline(always)]
    pub(crate) fn adc_start(&mut self, now: u64) {
        let ch = (self.regs[addr::ADCON0 as usize] >> 3) & 7;
        let elapsed = now - self.p.adc.acquiring_since;
        let key = timing_key(self.options.clock_hz, self.adcs());
        let adc = &self.p.adc;
        let (t, inputs) = (&adc.timing, &adc.inputs);
        let short = elapsed < t.tacq;
        if t.key != key
            || t.tad_short.is_some()
            || !(inputs.valid && inputs.channel == ch)
            || (short && !self.warnings.is_full())
        {
            return self.adc_start_checked(now);
        }
        let cycles = t.cycles;
        if short {
            self.warnings.count_dropped();
        }
        self.adc_convert(ch, now + cycles);
    }

    /// Convert the cached inputs of channel `ch`: the result at `done`.
    #[inline(always)]
    fn adc_convert(&mut self, ch: u8, done: u64) {
        let adc = &mut self.p.adc;
        adc.sample = adc.inputs.sample;
        adc.vref = adc.inputs.vref;
        adc.channel = ch;
        self.schedule(Event::AdcDone, done);
    }

    /// [`Mcu::adc_start`] with the caches filled and the warnings made.
    #[cold]
    #[inline(never)]
    fn adc_start_checked(&mut self, now: u64) {
        let ch = (self.regs[addr::ADCON0 as usize] >> 3) & 7;
        let elapsed = now - self.p.adc.acquiring_since;
        let t = self.adc_timing();
        let (short, tad_short, cycles) = (elapsed < t.tacq, t.tad_short, t.cycles);
        if short {
            self.warn_with(|| Warning::AdcAcquisition {
                cycle: now,
                channel: ch,
                elapsed_cycles: elapsed,
            });
        }
        if let Some(tad_ns) = tad_short {
            self.warn_with(|| Warning::AdcTadTooShort { cycle: now, tad_ns });
        }
        let inputs = &self.p.adc.inputs;
        if !(inputs.valid && inputs.channel == ch) {
            self.adc_sample_inputs(ch);
        }
        self.adc_convert(ch, now + cycles);
    }

    /// Sample channel `ch`'s pin voltage and the references into the
    /// inputs cache.
    #[cold]
    #[inline(never)]
    fn adc_sample_inputs(&mut self, ch: u8) {
        let (sample, vref) = (self.pin_voltage(channel_pin(ch)), self.adc_vrefs());
        let inputs = &mut self.p.adc.inputs;
        (inputs.valid, inputs.channel) = (true, ch);
        (inputs.sample, inputs.vref) = (sample, vref);
    }

    /// Something a conversion start samples may have changed: the next
    /// start samples the pin and the references afresh (see `Inputs`).
    #[inline(always)]
    pub(crate) fn adc_inputs_changed(&mut self) {
        self.p.adc.inputs.valid = false;
    }

    /// The 10-bit result of converting `sample` against `(plus, minus)`.
    fn adc_code(sample: f64, (plus, minus): (f64, f64)) -> u16 {
        let span = plus - minus;
        if span <= 0.0 {
            0
        } else {
            // Clamped first, the cast's truncation is the floor.
            ((sample - minus) * 1024.0 / span).clamp(0.0, 1023.0) as u16
        }
    }

    /// The conversion ends at cycle `at`.
    pub(crate) fn adc_done(&mut self, at: u64) {
        let (sample, vref) = (self.p.adc.sample, self.p.adc.vref);
        let key = [sample.to_bits(), vref.0.to_bits(), vref.1.to_bits()];
        let code = match self.p.adc.inputs.result {
            Some((k, code)) if k == key => code,
            _ => {
                let code = Self::adc_code(sample, vref);
                self.p.adc.inputs.result = Some((key, code));
                code
            }
        };
        let (hi, lo) = if self.regs[addr::ADCON1 as usize] & 0x80 != 0 {
            ((code >> 8) as u8, code as u8)
        } else {
            ((code >> 2) as u8, ((code & 3) << 6) as u8)
        };
        self.regs[addr::ADRESH as usize] = hi;
        self.regs[addr::ADRESL as usize] = lo;
        self.regs[addr::ADCON0 as usize] &= !0x04;
        self.raise_flag(addr::PIR1, 0x40, at);
        self.p.adc.acquiring_since = at;
        let (channel, volts) = (self.p.adc.channel, self.p.adc.sample);
        if let Some(log) = self.adc_log.as_mut() {
            log.push(AdcConversion {
                cycle: at,
                channel,
                volts,
                result: code,
            });
        }
    }

    /// Log completed conversions from now on (`on`, an empty log) or stop
    /// logging. Resets do not change it; the log holds at most
    /// [`crate::log::ADC_CAPACITY`] conversions between two takes.
    pub fn set_adc_log(&mut self, on: bool) {
        self.adc_log = on.then(|| crate::log::Log::new(crate::log::ADC_CAPACITY));
    }

    /// Move the conversions logged so far into `out`.
    pub fn take_adc_conversions(&mut self, out: &mut Vec<AdcConversion>) {
        if let Some(log) = self.adc_log.as_mut() {
            log.take(out);
        }
    }

    /// Conversions that did not fit in the log (0 when logging is off).
    pub fn adc_conversions_dropped(&self) -> u64 {
        self.adc_log.as_ref().map_or(0, |l| l.dropped())
    }
}

/// ADCON0, ADCON1 (also the analog/digital pin configuration, `ports.rs`),
/// ADRESH and ADRESL.
impl Peripheral for Adc {
    const SFRS: &'static [(u16, Path)] = &[
        (addr::ADRESH, Path::PlainRead),
        (addr::ADRESL, Path::PlainRead),
        (addr::ADCON0, Path::PlainRead),
        (addr::ADCON1, Path::PlainRead),
    ];
    const LINKS: &'static [Owner] = &[Owner::ports];
    fn write(m: &mut Mcu, a: u16, v: u8) {
        match a {
            addr::ADCON0 => m.adcon0_write(v),
            addr::ADCON1 => {
                m.store_sfr(a, v);
                m.port_config_changed();
            }
            _ => m.store_sfr(a, v),
        }
    }
    fn reset(m: &mut Mcu, _kind: ResetKind) {
        m.p.adc = Adc::default();
    }
}
