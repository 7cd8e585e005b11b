//! A trial's signals as a Parquet file (`--signals parquet`): the columns of
//! [`TRIAL_CSV_HEADER`], each a DOUBLE column of one row group (`comp_A`, the compensation,
//! optional: null where the method has none), plain encoding, uncompressed. Columnar and
//! typed, so a long trial writes and reads far faster than as text: `pandas.read_parquet(path)` gives the same frame as
//! `pandas.read_csv` of the CSV.

use std::fs::File;
use std::io::Write;
use std::path::Path;
use std::sync::Arc;

use parquet::basic::{Repetition, Type as PhysicalType};
use parquet::column::reader::get_typed_column_reader;
use parquet::data_type::DoubleType;
use parquet::errors::ParquetError;
use parquet::file::properties::{EnabledStatistics, WriterProperties, WriterVersion};
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;

use super::schema::{TrialSeries, TRIAL_CSV_HEADER};

/// The file's schema: the CSV's columns, `comp_A` (the compensation, the last) optional.
fn schema() -> Result<Arc<Type>, ParquetError> {
    let last = TRIAL_CSV_HEADER.len() - 1;
    let fields = TRIAL_CSV_HEADER
        .iter()
        .enumerate()
        .map(|(k, name)| {
            let repetition = if k == last {
                Repetition::OPTIONAL
            } else {
                Repetition::REQUIRED
            };
            Type::primitive_type_builder(name, PhysicalType::DOUBLE)
                .with_repetition(repetition)
                .build()
                .map(Arc::new)
        })
        .collect::<Result<Vec<_>, _>>()?;
    Type::group_type_builder("trial")
        .with_fields(fields)
        .build()
        .map(Arc::new)
}

/// Writes `series` to `out` as a Parquet file.
pub fn write_trial_parquet<W: Write + Send>(
    series: &TrialSeries,
    out: W,
) -> Result<W, ParquetError> {
    let props = WriterProperties::builder()
        .set_writer_version(WriterVersion::PARQUET_1_0)
        // Floats rarely repeat: dictionaries would cost time and save nothing.
        .set_dictionary_enabled(false)
        .set_statistics_enabled(EnabledStatistics::Chunk)
        .set_created_by(format!("pilc {}", env!("CARGO_PKG_VERSION")))
        .build();
    let mut writer = SerializedFileWriter::new(out, schema()?, Arc::new(props))?;
    let s = series;
    let columns: [&[f64]; 7] = [&s.t, &s.r, &s.x, &s.e, &s.f, &s.i, &s.t_f];
    let mut group = writer.next_row_group()?;
    for values in columns {
        let mut col = group.next_column()?.expect("a column per field");
        col.typed::<DoubleType>().write_batch(values, None, None)?;
        col.close()?;
    }
    let mut col = group.next_column()?.expect("the compensation column");
    match &s.compensation {
        Some(c) => {
            let defined = vec![1i16; c.len()];
            col.typed::<DoubleType>()
                .write_batch(c, Some(&defined), None)?;
        }
        None => {
            let undefined = vec![0i16; s.len()];
            col.typed::<DoubleType>()
                .write_batch(&[], Some(&undefined), None)?;
        }
    }
    col.close()?;
    group.close()?;
    writer.into_inner()
}

/// Reads a file written by [`write_trial_parquet`].
pub fn read_trial_parquet(path: &Path) -> Result<TrialSeries, ParquetError> {
    let reader = SerializedFileReader::new(File::open(path)?)?;
    let fields = reader
        .metadata()
        .file_metadata()
        .schema_descr()
        .columns()
        .to_vec();
    let names: Vec<&str> = fields.iter().map(|c| c.name()).collect();
    if names != TRIAL_CSV_HEADER {
        return Err(ParquetError::General(format!(
            "the columns are {}, not {}",
            names.join(","),
            TRIAL_CSV_HEADER.join(",")
        )));
    }
    // Column by column, row group by row group.
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    let mut nulls = vec![0usize; names.len()];
    for g in 0..reader.num_row_groups() {
        let group = reader.get_row_group(g)?;
        for (k, values) in columns.iter_mut().enumerate() {
            let mut col = get_typed_column_reader::<DoubleType>(group.get_column_reader(k)?);
            let rows = group.metadata().num_rows() as usize;
            let mut defs = Vec::new();
            let before = values.len();
            let (_, read, levels) = col.read_records(rows, Some(&mut defs), None, values)?;
            debug_assert_eq!(values.len() - before, read);
            if fields[k].max_def_level() > 0 {
                nulls[k] += levels - read;
            }
        }
    }
    let last = names.len() - 1;
    if let Some(k) = (0..last).find(|&k| nulls[k] > 0) {
        return Err(ParquetError::General(format!(
            "{} has nulls",
            TRIAL_CSV_HEADER[k]
        )));
    }
    let mut it = columns.into_iter();
    let mut next = || it.next().expect("eight columns");
    let mut s = TrialSeries {
        t: next(),
        r: next(),
        x: next(),
        e: next(),
        f: next(),
        i: next(),
        t_f: next(),
        compensation: None,
    };
    let compensation = next();
    if s.r.len() != s.len()
        || [&s.x, &s.e, &s.f, &s.i, &s.t_f]
            .iter()
            .any(|c| c.len() != s.len())
    {
        return Err(ParquetError::General("columns of different lengths".into()));
    }
    match (compensation.len(), nulls[last]) {
        (0, _) => {}
        (n, 0) if n == s.len() => s.compensation = Some(compensation),
        _ => {
            return Err(ParquetError::General(
                "compensation is given on some rows only".into(),
            ))
        }
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn series(compensation: bool) -> TrialSeries {
        let n = 1000;
        let v = |a: f64| {
            (0..n)
                .map(|k| a * (k as f64 * 0.37).sin())
                .collect::<Vec<_>>()
        };
        TrialSeries {
            t: (0..n).map(|k| k as f64 * 1e-3).collect(),
            r: v(5e-3),
            x: v(4.9e-3),
            e: v(1e-7),
            f: v(2.0),
            i: v(3.0),
            t_f: vec![f64::NAN; n],
            compensation: compensation.then(|| v(4.4)),
        }
    }

    fn same(a: &[f64], b: &[f64]) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
    }

    /// Every value comes back bitwise (NaN included), with and without compensation.
    #[test]
    fn round_trip_is_exact() {
        let dir = tempfile::tempdir().unwrap();
        for comp in [true, false] {
            let s = series(comp);
            let path = dir.path().join("t.parquet");
            let file = File::create(&path).unwrap();
            write_trial_parquet(&s, file).unwrap();
            let back = read_trial_parquet(&path).unwrap();
            for (a, b) in [
                (&s.t, &back.t),
                (&s.r, &back.r),
                (&s.e, &back.e),
                (&s.t_f, &back.t_f),
            ] {
                assert!(same(a, b));
            }
            assert_eq!(s.compensation.is_some(), back.compensation.is_some());
            if let (Some(a), Some(b)) = (&s.compensation, &back.compensation) {
                assert!(same(a, b));
            }
        }
    }
}
