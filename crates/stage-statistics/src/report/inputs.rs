//! The upstream tables the report reads, by handle.

use ::engine::{Ctx, Handle, StageError, Table};

use crate::confidence::{CONFIDENCE, EXCEEDANCE};
use crate::distribution::{CHI_SQUARE, GUMBEL_FITS};
use crate::impact::{IMPACT_FACTORS, STATIC};
use crate::reliability::{RATING, RELIABILITY};

/// The modes stage's fundamental frequencies (`stage-modes`, not linked: the statistics rerun on
/// its table, not on its code; the pipeline checks it is among that stage's outputs).
pub const MODES_F1: Handle = Handle::new("modes", "f1");

/// What the report reads, in the order of its `READS`.
pub const READS: [Handle; 9] = [MODES_F1, STATIC, IMPACT_FACTORS, CHI_SQUARE, GUMBEL_FITS, CONFIDENCE, EXCEEDANCE, RELIABILITY, RATING];

/// The report's upstream tables.
pub struct Inputs {
    pub f1: Table,
    pub stat: Table,
    pub ims: Table,
    pub chi: Table,
    pub fits: Table,
    pub conf: Table,
    pub exc: Table,
    pub reliability: Table,
    pub rating: Table,
}

impl Inputs {
    pub fn read(ctx: &Ctx) -> Result<Inputs, StageError> {
        Ok(Inputs {
            f1: ctx.read(MODES_F1)?,
            stat: ctx.read(STATIC)?,
            ims: ctx.read(IMPACT_FACTORS)?,
            chi: ctx.read(CHI_SQUARE)?,
            fits: ctx.read(GUMBEL_FITS)?,
            conf: ctx.read(CONFIDENCE)?,
            exc: ctx.read(EXCEEDANCE)?,
            reliability: ctx.read(RELIABILITY)?,
            rating: ctx.read(RATING)?,
        })
    }
}
