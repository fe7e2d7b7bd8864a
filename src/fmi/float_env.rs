//! The floating-point environment that the model is compiled for, whatever the master's.
//!
//! Rust (LLVM) compiles for the default environment: round to nearest, subnormals kept,
//! every exception masked. A master may run in another one: with floating-point traps on
//! to debug its own code (`feenableexcept`, Fortran's `-ffpe-trap`), with flush-to-zero,
//! with another rounding mode. Under traps the model's normal work would end the master's
//! process with SIGFPE: its four-wheel lanes work through the formulas of a lifted wheel
//! too and then select, raising the invalid and divide-by-zero flags on the way (on the
//! project's table at 135 m/s within 0.2 s). Under another rounding mode or flush-to-zero
//! its results would no longer be the engine's, bit for bit.
//!
//! So each FMI call runs in the default environment, and gives the master back its own
//! exactly, its sticky flags included and none of the call's: a master that checks
//! `fetestexcept(FE_INVALID)` after a call learns of its own operations only, not of the
//! lanes' selects. On x86-64, the FMU's platform, that environment is MXCSR: the model's
//! code does no x87 arithmetic. Elsewhere the guard does nothing.

/// While alive, the calling thread is in the default floating-point environment; dropped,
/// it is back in the one it was in before.
pub struct DefaultFloatingPoint {
    /// The master's environment.
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    master: u32,
}

impl DefaultFloatingPoint {
    pub fn enter() -> Self {
        #[cfg(target_arch = "x86_64")]
        {
            let master = mxcsr::read();
            // Flags raised before are no mode: only a master's own modes need replacing.
            if master & !mxcsr::FLAGS != mxcsr::DEFAULT {
                mxcsr::write(mxcsr::DEFAULT);
            }
            Self { master }
        }
        #[cfg(not(target_arch = "x86_64"))]
        Self { master: 0 }
    }
}

impl Drop for DefaultFloatingPoint {
    fn drop(&mut self) {
        #[cfg(target_arch = "x86_64")]
        mxcsr::write(self.master);
    }
}

#[cfg(target_arch = "x86_64")]
mod mxcsr {
    use std::arch::asm;

    /// MXCSR at power-up, as Rust assumes it: every exception masked (bits 7–12), round
    /// to nearest (bits 13–14 clear), neither flush-to-zero (bit 15) nor
    /// denormals-are-zero (bit 6); no flag raised.
    pub const DEFAULT: u32 = 0x1F80;
    /// The sticky exception flags (bits 0–5): the record of what happened, not a mode.
    pub const FLAGS: u32 = 0x3F;

    pub fn read() -> u32 {
        let mut value: u32 = 0;
        // SAFETY: stmxcsr stores the register into the u32 it is given.
        unsafe {
            asm!("stmxcsr [{}]", in(reg) &mut value, options(nostack, preserves_flags));
        }
        value
    }

    pub fn write(value: u32) {
        // SAFETY: ldmxcsr loads the register from the u32 it is given. Values come from
        // `read` (the master's own) or are DEFAULT; no reserved bit is set either way.
        unsafe {
            asm!("ldmxcsr [{}]", in(reg) &value, options(nostack, preserves_flags, readonly));
        }
    }
}
