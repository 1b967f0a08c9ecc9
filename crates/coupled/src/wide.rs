//! The time loop's arithmetic on wide vector units where the processor has them.
//!
//! The lanes of `lanes.rs` are independent, so their loops vectorise; with AVX2 four lanes go
//! through an instruction instead of two. The right-hand sides are compiled twice, for the
//! baseline x86-64 and with AVX2 (by `pulp`'s dispatch: a safe wrapper of the processor's
//! feature check), and the processor chooses one at run time. Both do the same IEEE operations
//! in the same order: Rust never fuses a multiply and an add on its own, and vectorising
//! independent lanes reorders nothing within a lane. So the results are the same bits on every
//! machine (tested against the baseline build in `verify_lanes.rs`; the paper run's committed
//! results are the check at scale).

use std::sync::OnceLock;

/// The widest instruction set of this processor, detected once.
pub(crate) fn arch() -> pulp::Arch {
    static ARCH: OnceLock<pulp::Arch> = OnceLock::new();
    *ARCH.get_or_init(pulp::Arch::new)
}
