//! `[response]`: the response the impact factor is taken from (issue 21's cause study). The
//! paper's, and the default, is the governing girder's mid-span deflection (§5); the table may
//! be left out. `stage_response::Kind` is the stage's copy, mapped in `src/stages.rs` by an
//! exhaustive match.

use serde::{Deserialize, Deserializer, Serialize};

use config::checker::one_of;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Default)]
pub enum ResponseKind {
    /// The girders' mid-span deflection (the paper).
    #[default]
    MidspanDeflection,
    /// The largest deflection along the girder's middle third.
    PeakDeflection,
    /// The girder's bottom-fibre strain at mid-span (bending, what a strain gauge reads).
    BottomStrain,
}

impl ResponseKind {
    /// The TOML spellings.
    pub const NAMES: [(&'static str, ResponseKind); 3] = [
        ("midspan-deflection", ResponseKind::MidspanDeflection),
        ("peak-deflection", ResponseKind::PeakDeflection),
        ("bottom-strain", ResponseKind::BottomStrain),
    ];

    /// The paper's response: a stage's key leaves the kind out then, so the paper run's keys
    /// stay what they were before the table existed.
    pub fn is_paper(&self) -> bool {
        *self == ResponseKind::MidspanDeflection
    }
}

impl<'de> Deserialize<'de> for ResponseKind {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        one_of(d, &Self::NAMES)
    }
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawResponse {
    #[serde(default)]
    pub kind: ResponseKind,
}

#[derive(Debug, Clone, Serialize)]
pub struct ResponsePlan {
    pub kind: ResponseKind,
}

impl From<RawResponse> for ResponsePlan {
    fn from(r: RawResponse) -> Self {
        ResponsePlan { kind: r.kind }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_kinds_are_read_by_name_and_others_refused() {
        let read = |t: &str| toml::from_str::<RawResponse>(t).map(|r| r.kind).map_err(|e| e.message().to_string());
        assert_eq!(read(""), Ok(ResponseKind::MidspanDeflection));
        assert_eq!(read("kind = \"bottom-strain\""), Ok(ResponseKind::BottomStrain));
        assert_eq!(read("kind = \"peak-deflection\""), Ok(ResponseKind::PeakDeflection));
        let e = read("kind = \"moment\"").unwrap_err();
        assert!(e.contains("\"midspan-deflection\", \"peak-deflection\", \"bottom-strain\""), "{e}");
        assert!(read("kinds = \"bottom-strain\"").is_err());
    }
}
