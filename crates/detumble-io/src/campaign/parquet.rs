//! `results.parquet`: the campaign's [`Table`] as one Parquet row group, every column optional
//! (an empty CSV cell is a null), typed by [`ColKind`]: `INT64`, `DOUBLE`, `BOOLEAN`, or
//! `BYTE_ARRAY` annotated `STRING`. Uncompressed and dictionary-free, written with the
//! `parquet` crate's low-level column writer (no Arrow, no codecs: see the crate's
//! `Cargo.toml`), so pandas, polars, DuckDB or Spark read it as they are.
//!
//! Owns the Parquet schema of a table; behind the `parquet` feature (on in the CLI).

use super::results::{Cell, ColKind, Table};
use parquet::basic::{LogicalType, Repetition, Type as Physical};
use parquet::data_type::{BoolType, ByteArray, ByteArrayType, DoubleType, Int64Type};
use parquet::file::properties::WriterProperties;
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;
use std::sync::Arc;

fn err(e: parquet::errors::ParquetError) -> String {
    format!("parquet: {e}")
}

fn schema(t: &Table) -> Result<Type, String> {
    let fields = t
        .columns
        .iter()
        .map(|c| {
            let (physical, logical) = match c.kind {
                ColKind::Int => (Physical::INT64, None),
                ColKind::Float => (Physical::DOUBLE, None),
                ColKind::Bool => (Physical::BOOLEAN, None),
                ColKind::Text => (Physical::BYTE_ARRAY, Some(LogicalType::String)),
            };
            Type::primitive_type_builder(&c.name, physical)
                .with_repetition(Repetition::OPTIONAL)
                .with_logical_type(logical)
                .build()
                .map(Arc::new)
                .map_err(err)
        })
        .collect::<Result<Vec<_>, _>>()?;
    Type::group_type_builder("detumble_campaign")
        .with_fields(fields)
        .build()
        .map_err(err)
}

/// The non-null values of column `i` and the definition levels (1 present, 0 null).
fn column<T>(t: &Table, i: usize, get: impl Fn(&Cell) -> Option<T>) -> (Vec<T>, Vec<i16>) {
    let mut values = Vec::new();
    let levels = t
        .rows
        .iter()
        .map(|r| match get(&r[i]) {
            Some(v) => {
                values.push(v);
                1
            }
            None => 0,
        })
        .collect();
    (values, levels)
}

/// The bytes of `results.parquet` for `t`.
pub fn to_parquet(t: &Table) -> Result<Vec<u8>, String> {
    let props = WriterProperties::builder()
        .set_dictionary_enabled(false)
        .set_created_by(format!("detumble {}", env!("CARGO_PKG_VERSION")))
        .build();
    let mut buf = Vec::new();
    let mut w =
        SerializedFileWriter::new(&mut buf, Arc::new(schema(t)?), Arc::new(props)).map_err(err)?;
    let mut rg = w.next_row_group().map_err(err)?;
    let mut i = 0;
    while let Some(mut col) = rg.next_column().map_err(err)? {
        let written = match t.columns[i].kind {
            ColKind::Int => {
                let (v, d) = column(t, i, |c| match c {
                    Cell::Int(x) => Some(*x),
                    _ => None,
                });
                col.typed::<Int64Type>().write_batch(&v, Some(&d), None)
            }
            ColKind::Float => {
                let (v, d) = column(t, i, Cell::as_f64);
                col.typed::<DoubleType>().write_batch(&v, Some(&d), None)
            }
            ColKind::Bool => {
                let (v, d) = column(t, i, |c| match c {
                    Cell::Bool(b) => Some(*b),
                    _ => None,
                });
                col.typed::<BoolType>().write_batch(&v, Some(&d), None)
            }
            ColKind::Text => {
                let (v, d) = column(t, i, |c| match c {
                    Cell::Null => None,
                    c => Some(ByteArray::from(c.text().into_bytes())),
                });
                col.typed::<ByteArrayType>().write_batch(&v, Some(&d), None)
            }
        };
        written.map_err(err)?;
        col.close().map_err(err)?;
        i += 1;
    }
    rg.close().map_err(err)?;
    w.close().map_err(err)?;
    Ok(buf)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::campaign::results::Column;
    use parquet::file::reader::{FileReader, SerializedFileReader};
    use parquet::record::Field;

    #[test]
    fn a_table_reads_back_with_its_types_and_nulls() {
        let col = |name: &str, kind| Column {
            name: name.into(),
            kind,
        };
        let t = Table {
            columns: vec![
                col("index", ColKind::Int),
                col("uncertainty.delay_s", ColKind::Float),
                col("outcome", ColKind::Text),
                col("counter_rotating", ColKind::Bool),
            ],
            rows: vec![
                vec![
                    Cell::Int(0),
                    Cell::Float(0.005),
                    Cell::Text("finished".into()),
                    Cell::Bool(false),
                ],
                vec![
                    Cell::Int(1),
                    Cell::Null,
                    Cell::Text("aborted".into()),
                    Cell::Null,
                ],
            ],
        };
        let bytes = to_parquet(&t).unwrap();
        assert_eq!(&bytes[..4], b"PAR1");
        assert_eq!(to_parquet(&t).unwrap(), bytes, "deterministic");
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("r.parquet");
        std::fs::write(&p, &bytes).unwrap();
        let r = SerializedFileReader::new(std::fs::File::open(&p).unwrap()).unwrap();
        assert_eq!(r.metadata().file_metadata().num_rows(), 2);
        let rows: Vec<Vec<(String, Field)>> = r
            .get_row_iter(None)
            .unwrap()
            .map(|row| {
                row.unwrap()
                    .get_column_iter()
                    .map(|(n, f)| (n.clone(), f.clone()))
                    .collect()
            })
            .collect();
        assert_eq!(
            rows[0][1],
            ("uncertainty.delay_s".into(), Field::Double(0.005))
        );
        assert_eq!(rows[0][2].1, Field::Str("finished".into()));
        assert_eq!(rows[0][3].1, Field::Bool(false));
        assert_eq!(rows[1][0].1, Field::Long(1));
        assert_eq!(rows[1][1].1, Field::Null);
        assert_eq!(rows[1][3].1, Field::Null);
    }
}
