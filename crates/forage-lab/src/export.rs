//! Typed tables written as CSV or Parquet: trajectories, time series, and a
//! results folder's CSVs converted to Parquet (`forage sweep --parquet`).
//!
//! Parquet needs the `parquet` cargo feature (arrow-rs' `parquet` and
//! `arrow-array` crates); without it, asking for a `.parquet` file is an
//! error that says how to get it.

use crate::results::{self, float, Table};
use crate::LabError;
use std::path::Path;

/// One column's values. Integers that may be missing are `OptInt`
/// (written empty in CSV, null in Parquet).
#[derive(Clone, Debug, PartialEq)]
pub enum Column {
    Float(Vec<f64>),
    Int(Vec<i64>),
    OptInt(Vec<Option<i64>>),
    Bool(Vec<bool>),
    Str(Vec<String>),
}

impl Column {
    pub fn len(&self) -> usize {
        match self {
            Column::Float(v) => v.len(),
            Column::Int(v) => v.len(),
            Column::OptInt(v) => v.len(),
            Column::Bool(v) => v.len(),
            Column::Str(v) => v.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Row `i` as CSV text (floats always with a decimal point).
    fn cell(&self, i: usize) -> String {
        match self {
            Column::Float(v) => float(v[i]),
            Column::Int(v) => v[i].to_string(),
            Column::OptInt(v) => v[i].map_or(String::new(), |x| x.to_string()),
            Column::Bool(v) => v[i].to_string(),
            Column::Str(v) => v[i].clone(),
        }
    }

    /// The narrowest type every value of a CSV column reads as: integer,
    /// float (a decimal point, an exponent, `inf` or `NaN` anywhere makes
    /// the column float), boolean, else string. Empty cells in an integer
    /// column are missing values. A column of only empty cells is string.
    fn infer(values: Vec<String>) -> Column {
        let filled = || values.iter().filter(|v| !v.is_empty());
        let any = filled().next().is_some();
        if any && values.iter().all(|v| v.is_empty() || v.parse::<i64>().is_ok()) {
            return Column::OptInt(values.iter().map(|v| v.parse().ok()).collect());
        }
        if !values.is_empty() && values.iter().all(|v| v.parse::<f64>().is_ok()) {
            return Column::Float(values.iter().map(|v| v.parse().unwrap_or(f64::NAN)).collect());
        }
        if any && values.iter().all(|v| v == "true" || v == "false") {
            return Column::Bool(values.iter().map(|v| v == "true").collect());
        }
        Column::Str(values)
    }
}

/// Named columns of equal length.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Columns {
    pub names: Vec<String>,
    pub columns: Vec<Column>,
}

impl Columns {
    pub fn push(&mut self, name: &str, c: Column) {
        self.names.push(name.to_string());
        self.columns.push(c);
    }

    pub fn rows(&self) -> usize {
        self.columns.first().map_or(0, Column::len)
    }

    /// A CSV table with its types inferred per column (see `Column::infer`);
    /// integer columns become `OptInt`, then plain `Int` when none is missing.
    pub fn from_table(t: &Table) -> Columns {
        let mut out = Columns::default();
        for (j, name) in t.header.iter().enumerate() {
            let c = Column::infer(t.rows.iter().map(|r| r[j].clone()).collect());
            let c = match c {
                Column::OptInt(v) if v.iter().all(Option::is_some) => {
                    Column::Int(v.into_iter().flatten().collect())
                }
                c => c,
            };
            out.push(name, c);
        }
        out
    }

    pub fn to_csv(&self) -> String {
        let mut s = results::csv_line(&self.names);
        for i in 0..self.rows() {
            s.push_str(&results::csv_line(self.columns.iter().map(|c| c.cell(i))));
        }
        s
    }

    /// Writes CSV, or Parquet when the file name ends in `.parquet`.
    pub fn write(&self, path: &Path) -> Result<(), LabError> {
        if is_parquet(path) {
            self.write_parquet(path)
        } else {
            results::write_atomic(path, self.to_csv().as_bytes())
        }
    }

    /// Writes a Parquet file (snappy-compressed, one row group), through a
    /// temporary file and a rename like every other output.
    #[cfg(feature = "parquet")]
    pub fn write_parquet(&self, path: &Path) -> Result<(), LabError> {
        let bytes =
            parquet_io::encode(self).map_err(|e| LabError::new(format!("{}: {e}", path.display())))?;
        results::write_atomic(path, &bytes)
    }

    #[cfg(not(feature = "parquet"))]
    pub fn write_parquet(&self, path: &Path) -> Result<(), LabError> {
        Err(LabError::new(format!(
            "{}: this forage was built without Parquet support; rebuild it with `--features parquet` (e.g. `cargo install --path crates/forage --features parquet`) or write .csv",
            path.display()
        )))
    }
}

/// Whether a path asks for Parquet (by its extension).
pub fn is_parquet(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("parquet"))
}

/// Whether this build writes Parquet.
pub const PARQUET: bool = cfg!(feature = "parquet");

/// Writes `NAME.parquet` beside each `NAME.csv` of a results folder
/// (`runs`, `robots`, `robot_states`, `series`), types inferred per column.
pub fn folder_to_parquet(dir: &Path) -> Result<Vec<std::path::PathBuf>, LabError> {
    let mut written = Vec::new();
    for name in [
        results::RUNS,
        results::ROBOTS,
        results::ROBOT_STATES,
        results::SERIES,
    ] {
        let csv = dir.join(name);
        if let Some(t) = results::read_table(&csv)? {
            let out = csv.with_extension("parquet");
            Columns::from_table(&t).write_parquet(&out)?;
            written.push(out);
        }
    }
    Ok(written)
}

#[cfg(feature = "parquet")]
pub mod parquet_io {
    //! Parquet through arrow-rs: columns to an arrow record batch to a file.

    use super::{Column, Columns};
    use arrow_array::{ArrayRef, BooleanArray, Float64Array, Int64Array, RecordBatch, StringArray};
    use arrow_schema::{DataType, Field, Schema};
    use parquet::arrow::ArrowWriter;
    use parquet::basic::Compression;
    use parquet::file::properties::WriterProperties;
    use std::sync::Arc;

    /// The file's bytes.
    pub fn encode(c: &Columns) -> Result<Vec<u8>, String> {
        let mut fields = Vec::new();
        let mut arrays: Vec<ArrayRef> = Vec::new();
        for (name, col) in c.names.iter().zip(&c.columns) {
            let (dt, nullable, a): (DataType, bool, ArrayRef) = match col {
                Column::Float(v) => (DataType::Float64, false, Arc::new(Float64Array::from(v.clone()))),
                Column::Int(v) => (DataType::Int64, false, Arc::new(Int64Array::from(v.clone()))),
                Column::OptInt(v) => (DataType::Int64, true, Arc::new(Int64Array::from(v.clone()))),
                Column::Bool(v) => (DataType::Boolean, false, Arc::new(BooleanArray::from(v.clone()))),
                Column::Str(v) => (
                    DataType::Utf8,
                    false,
                    Arc::new(StringArray::from_iter_values(v.iter())),
                ),
            };
            fields.push(Field::new(name, dt, nullable));
            arrays.push(a);
        }
        let schema = Arc::new(Schema::new(fields));
        let batch = RecordBatch::try_new(schema.clone(), arrays).map_err(|e| e.to_string())?;
        let props = WriterProperties::builder()
            .set_compression(Compression::SNAPPY)
            .set_created_by(format!("forage {}", env!("CARGO_PKG_VERSION")))
            .build();
        let mut buf = Vec::new();
        let mut w = ArrowWriter::try_new(&mut buf, schema, Some(props)).map_err(|e| e.to_string())?;
        w.write(&batch).map_err(|e| e.to_string())?;
        w.close().map_err(|e| e.to_string())?;
        Ok(buf)
    }

    /// Reads a Parquet file back into columns (for tests and checks).
    pub fn read(path: &std::path::Path) -> Result<Columns, String> {
        use arrow_array::Array;
        use parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder;
        let file = std::fs::File::open(path).map_err(|e| format!("{}: {e}", path.display()))?;
        let reader = ParquetRecordBatchReaderBuilder::try_new(file)
            .map_err(|e| e.to_string())?
            .build()
            .map_err(|e| e.to_string())?;
        let mut out: Option<Columns> = None;
        for batch in reader {
            let batch = batch.map_err(|e| e.to_string())?;
            let o = out.get_or_insert_with(|| Columns {
                names: batch.schema().fields().iter().map(|f| f.name().clone()).collect(),
                columns: Vec::new(),
            });
            for (j, a) in batch.columns().iter().enumerate() {
                let any = a.as_any();
                let col = if let Some(x) = any.downcast_ref::<Float64Array>() {
                    Column::Float(x.values().to_vec())
                } else if let Some(x) = any.downcast_ref::<Int64Array>() {
                    if x.null_count() > 0 || batch.schema().field(j).is_nullable() {
                        Column::OptInt((0..x.len()).map(|i| x.is_valid(i).then(|| x.value(i))).collect())
                    } else {
                        Column::Int(x.values().to_vec())
                    }
                } else if let Some(x) = any.downcast_ref::<BooleanArray>() {
                    Column::Bool((0..x.len()).map(|i| x.value(i)).collect())
                } else if let Some(x) = any.downcast_ref::<StringArray>() {
                    Column::Str((0..x.len()).map(|i| x.value(i).to_string()).collect())
                } else {
                    return Err(format!("column {} has an unexpected type {}", j, a.data_type()));
                };
                if o.columns.len() <= j {
                    o.columns.push(col);
                } else {
                    append(&mut o.columns[j], col);
                }
            }
        }
        Ok(out.unwrap_or_default())
    }

    fn append(into: &mut Column, more: Column) {
        match (into, more) {
            (Column::Float(a), Column::Float(b)) => a.extend(b),
            (Column::Int(a), Column::Int(b)) => a.extend(b),
            (Column::OptInt(a), Column::OptInt(b)) => a.extend(b),
            (Column::Bool(a), Column::Bool(b)) => a.extend(b),
            (Column::Str(a), Column::Str(b)) => a.extend(b),
            // The batches of one file share its schema.
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn infer(v: &[&str]) -> Column {
        let t = Table {
            header: vec!["c".into()],
            rows: v.iter().map(|s| vec![s.to_string()]).collect(),
            ..Table::default()
        };
        Columns::from_table(&t).columns.remove(0)
    }

    #[test]
    fn column_types_follow_the_values_as_written() {
        assert_eq!(infer(&["1", "20"]), Column::Int(vec![1, 20]));
        assert_eq!(infer(&["1", ""]), Column::OptInt(vec![Some(1), None]));
        assert_eq!(infer(&["12.0", "3"]), Column::Float(vec![12.0, 3.0]));
        assert!(matches!(infer(&["inf", "NaN"]), Column::Float(_)));
        assert_eq!(infer(&["true", "false"]), Column::Bool(vec![true, false]));
        assert_eq!(
            infer(&["global", "10.0"]),
            Column::Str(vec!["global".into(), "10.0".into()])
        );
        assert_eq!(infer(&["", ""]), Column::Str(vec![String::new(), String::new()]));
        assert_eq!(
            infer(&["1.5", ""]),
            Column::Str(vec!["1.5".into(), String::new()])
        );
    }

    #[test]
    fn csv_writes_floats_as_floats_and_missing_as_empty() {
        let mut c = Columns::default();
        c.push("t", Column::Float(vec![12.0, 0.1]));
        c.push("n", Column::OptInt(vec![None, Some(3)]));
        c.push("s", Column::Str(vec!["a,b".into(), "c".into()]));
        assert_eq!(c.to_csv(), "t,n,s\n12.0,,\"a,b\"\n0.1,3,c\n");
    }
}
