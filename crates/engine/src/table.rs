//! Column tables: the one format every stage exchanges and every results file uses.
//!
//! A [`Table`] is a list of named, equally long columns of `i64`, `f64`, `String` or
//! `bool`. Stages build tables; the engine alone turns them into Parquet bytes (with pinned
//! writer settings, so the same table always gives the same bytes) and back. Physics rooms
//! never see this type.

use std::io::Cursor;

use polars::prelude::{Column as PlColumn, DataFrame, DataType, ParquetCompression, ParquetReader, ParquetWriter, SerReader, StatisticsOptions};
use thiserror::Error;

/// One column of values.
#[derive(Debug, Clone, PartialEq)]
pub enum Column {
    I64(Vec<i64>),
    F64(Vec<f64>),
    Str(Vec<String>),
    Bool(Vec<bool>),
}

impl Column {
    pub fn len(&self) -> usize {
        match self {
            Column::I64(v) => v.len(),
            Column::F64(v) => v.len(),
            Column::Str(v) => v.len(),
            Column::Bool(v) => v.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The value of row `i` as text, for messages and diffs.
    pub fn cell(&self, i: usize) -> String {
        match self {
            Column::I64(v) => v[i].to_string(),
            Column::F64(v) => format!("{}", v[i]),
            Column::Str(v) => v[i].clone(),
            Column::Bool(v) => v[i].to_string(),
        }
    }

    fn type_name(&self) -> &'static str {
        match self {
            Column::I64(_) => "i64",
            Column::F64(_) => "f64",
            Column::Str(_) => "string",
            Column::Bool(_) => "bool",
        }
    }
}

#[derive(Debug, Error)]
pub enum TableError {
    #[error("table has no column `{0}`")]
    MissingColumn(String),
    #[error("column `{name}` is {found}, expected {expected}")]
    WrongType { name: String, found: &'static str, expected: &'static str },
    #[error("column `{name}` has {found} rows, the table has {expected}")]
    Ragged { name: String, found: usize, expected: usize },
    #[error("parquet: {0}")]
    Parquet(String),
}

/// A table of named columns, all of the same length.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    pub columns: Vec<(String, Column)>,
}

macro_rules! getter {
    ($fn:ident, $variant:ident, $t:ty, $tn:literal) => {
        pub fn $fn(&self, name: &str) -> Result<&[$t], TableError> {
            match self.column(name)? {
                Column::$variant(v) => Ok(v),
                other => Err(TableError::WrongType { name: name.to_string(), found: other.type_name(), expected: $tn }),
            }
        }
    };
}

impl Table {
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a column (builder style). Lengths are checked by [`Table::validate`].
    pub fn with(mut self, name: &str, column: Column) -> Self {
        self.columns.push((name.to_string(), column));
        self
    }

    pub fn height(&self) -> usize {
        self.columns.first().map_or(0, |(_, c)| c.len())
    }

    /// The table without the column `name` (the same table if it has none).
    pub fn without(mut self, name: &str) -> Self {
        self.columns.retain(|(n, _)| n != name);
        self
    }

    /// The column names, in order.
    pub fn names(&self) -> Vec<&str> {
        self.columns.iter().map(|(n, _)| n.as_str()).collect()
    }

    pub fn column(&self, name: &str) -> Result<&Column, TableError> {
        self.columns.iter().find(|(n, _)| n == name).map(|(_, c)| c).ok_or_else(|| TableError::MissingColumn(name.to_string()))
    }

    getter!(i64s, I64, i64, "i64");
    getter!(f64s, F64, f64, "f64");
    getter!(strs, Str, String, "string");
    getter!(bools, Bool, bool, "bool");

    pub fn validate(&self) -> Result<(), TableError> {
        let h = self.height();
        for (name, c) in &self.columns {
            if c.len() != h {
                return Err(TableError::Ragged { name: name.clone(), found: c.len(), expected: h });
            }
        }
        Ok(())
    }

    /// Parquet bytes with pinned settings: zstd at its default level, statistics off, one row
    /// group, no parallel encoding. Identical tables give identical bytes.
    pub fn to_parquet(&self) -> Result<Vec<u8>, TableError> {
        self.validate()?;
        let cols: Vec<PlColumn> = self
            .columns
            .iter()
            .map(|(n, c)| match c {
                Column::I64(v) => PlColumn::new(n.as_str().into(), v.as_slice()),
                Column::F64(v) => PlColumn::new(n.as_str().into(), v.as_slice()),
                Column::Str(v) => PlColumn::new(n.as_str().into(), v.as_slice()),
                Column::Bool(v) => PlColumn::new(n.as_str().into(), v.as_slice()),
            })
            .collect();
        let mut df = DataFrame::new(self.height(), cols).map_err(pq)?;
        let mut out = Vec::new();
        ParquetWriter::new(&mut out)
            .with_compression(ParquetCompression::Zstd(None))
            .with_statistics(StatisticsOptions::empty())
            .with_row_group_size(Some(1 << 30))
            .set_parallel(false)
            .finish(&mut df)
            .map_err(pq)?;
        Ok(out)
    }

    pub fn from_parquet(bytes: &[u8]) -> Result<Table, TableError> {
        let df = ParquetReader::new(Cursor::new(bytes)).finish().map_err(pq)?;
        let mut t = Table::new();
        for c in df.columns() {
            let name = c.name().to_string();
            let s = c.as_materialized_series();
            let col = match s.dtype() {
                DataType::Int64 => Column::I64(s.i64().map_err(pq)?.into_no_null_iter().collect()),
                DataType::Float64 => Column::F64(s.f64().map_err(pq)?.into_no_null_iter().collect()),
                DataType::String => Column::Str(s.str().map_err(pq)?.iter().map(|v| v.unwrap_or_default().to_string()).collect()),
                DataType::Boolean => Column::Bool(s.bool().map_err(pq)?.iter().map(|v| v.unwrap_or_default()).collect()),
                other => return Err(TableError::Parquet(format!("column `{name}`: type {other}"))),
            };
            t.columns.push((name, col));
        }
        Ok(t)
    }
}

fn pq(e: impl std::fmt::Display) -> TableError {
    TableError::Parquet(e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Table {
        Table::new()
            .with("bridge", Column::I64(vec![1, 2]))
            .with("freq_hz", Column::F64(vec![15.51, 6.58]))
            .with("kind", Column::Str(vec!["bending".into(), "torsion".into()]))
            .with("ok", Column::Bool(vec![true, false]))
    }

    #[test]
    fn parquet_round_trip_and_stable_bytes() {
        let t = sample();
        let a = t.to_parquet().unwrap();
        let b = t.to_parquet().unwrap();
        assert_eq!(a, b, "same table, same bytes");
        assert_eq!(Table::from_parquet(&a).unwrap(), t);
    }

    #[test]
    fn ragged_and_wrong_type_are_errors() {
        let t = sample().with("short", Column::F64(vec![1.0]));
        assert!(matches!(t.validate(), Err(TableError::Ragged { .. })));
        assert!(matches!(sample().f64s("kind"), Err(TableError::WrongType { .. })));
        assert!(matches!(sample().f64s("nope"), Err(TableError::MissingColumn(_))));
    }
}
