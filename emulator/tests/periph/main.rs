//! The integration tests of the on-chip peripherals through the chip
//! (DS39582 §3-§14), one binary (one link) with a module per peripheral and
//! the shared helpers in `util`:
//!
//! - `timer0_adc_ports`, `timers`: Timer0, A/D, ports; Timer1/2, CCP/PWM;
//! - `usart_eeprom`, `usart_sync`: the USART (asynchronous and synchronous),
//!   data EEPROM and flash;
//! - `mssp`, `i2c_slave`: SPI, I²C master and slave; `psp`: the parallel
//!   slave port; `comparator`: comparators and CVREF;
//! - `interrupts`: every interrupt source's latency; `wdt_sleep`, `power`:
//!   WDT, SLEEP, resets, PWRT/OST/BOR;
//! - `programs`: the self-checking programs of `tests/programs/`;
//! - `props`: no panic from random SFR writes, observers change nothing;
//! - `family`: the PIC16F87XA parts.
//!
//! Run one module with `cargo test -p picsim-emulator --test periph mssp::`.

mod comparator;
mod family;
mod i2c_slave;
mod interrupts;
mod mssp;
mod power;
mod programs;
mod props;
mod psp;
mod timer0_adc_ports;
mod timers;
mod usart_eeprom;
mod usart_sync;
mod util;
mod wdt_sleep;
