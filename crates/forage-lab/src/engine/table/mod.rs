//! Tables: a CSV file read back ([`Table`]), typed columns written as CSV
//! or Parquet ([`Columns`]), and the CSV text of one line and of one float.
//! A leaf: every other room that reads or writes a table uses these.
//!
//! Parquet needs the `parquet` cargo feature (arrow-rs' `parquet` and
//! `arrow-array` crates); without it, asking for a `.parquet` file is an
//! error that says how to get it.

#[cfg(feature = "parquet")]
pub mod parquet_io;

use crate::LabError;
use forage_scenario::output;
use std::path::Path;

/// A float as CSV text that reads back as a float: always with a decimal
/// point or an exponent (`12.0`, not `12`), shortest round-trip digits,
/// `inf` and `NaN` as pandas spells them.
pub fn float(x: f64) -> String {
    format!("{x:?}")
}

/// One CSV line (with its newline) from fields.
pub fn csv_line<I, S>(fields: I) -> String
where
    I: IntoIterator<Item = S>,
    S: AsRef<str>,
{
    let mut w = csv::WriterBuilder::new()
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    let rec: Vec<String> = fields.into_iter().map(|s| s.as_ref().to_string()).collect();
    w.write_record(&rec).expect("writing to memory");
    String::from_utf8(w.into_inner().expect("memory")).expect("utf-8 in, utf-8 out")
}

/// A CSV file read back: the header and whole records. A trailing line
/// without its newline (a write cut short) is dropped; a record that is not
/// UTF-8 or has the wrong number of fields is skipped and counted.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Table {
    pub header: Vec<String>,
    pub rows: Vec<Vec<String>>,
    /// 1-based line numbers of the records skipped as damaged, and of a
    /// last line cut short.
    pub damaged: Vec<u64>,
}

impl Table {
    pub fn col(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }
}

/// Reads a CSV file; `Ok(None)` when it does not exist.
pub fn read_table(path: &Path) -> Result<Option<Table>, LabError> {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(LabError::io(path, e)),
    };
    Ok(Some(parse_table(&bytes)))
}

/// Reads only the named columns of a CSV file (those it has, in the
/// order named) with [`read_table`]'s rules for damaged records: far less
/// to hold for a large file of which a report needs a few columns.
/// `Ok(None)` when it does not exist.
pub fn read_columns(path: &Path, names: &[&str]) -> Result<Option<Table>, LabError> {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(LabError::io(path, e)),
    };
    Ok(Some(parse_columns(&bytes, Some(names))))
}

/// A CSV file's bytes as a [`Table`] (see [`read_table`]).
pub fn parse_table(bytes: &[u8]) -> Table {
    parse_columns(bytes, None)
}

/// [`parse_table`], keeping only the columns `names` (all: None).
fn parse_columns(bytes: &[u8], names: Option<&[&str]>) -> Table {
    let end = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    let mut rd = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(&bytes[..end]);
    let mut t = Table::default();
    let mut rec = csv::ByteRecord::new();
    let mut first = true;
    // The file's header, and which of its columns are kept.
    let mut width = 0;
    let mut keep: Vec<usize> = Vec::new();
    loop {
        let line = rd.position().line();
        match rd.read_byte_record(&mut rec) {
            Ok(false) => break,
            Ok(true) => {}
            // Only an I/O error, impossible in memory: treat as the end.
            Err(_) => {
                t.damaged.push(line);
                break;
            }
        }
        let utf8 = rec.iter().all(|f| std::str::from_utf8(f).is_ok());
        let field = |j: usize| String::from_utf8_lossy(&rec[j]).into_owned();
        match () {
            _ if !utf8 => t.damaged.push(line),
            _ if first => {
                let header: Vec<String> = (0..rec.len()).map(field).collect();
                width = header.len();
                keep = match names {
                    None => (0..width).collect(),
                    Some(names) => names
                        .iter()
                        .filter_map(|n| header.iter().position(|h| h == n))
                        .collect(),
                };
                t.header = keep.iter().map(|&j| header[j].clone()).collect();
            }
            _ if rec.len() == width => t.rows.push(keep.iter().map(|&j| field(j)).collect()),
            _ => t.damaged.push(line),
        }
        first = false;
    }
    if end < bytes.len() {
        t.damaged
            .push(bytes[..end].iter().filter(|&&b| b == b'\n').count() as u64 + 1);
    }
    t
}

/// One column's values. Integers and floats that may be missing are
/// `OptInt` and `OptFloat` (written empty in CSV, null in Parquet): e.g.
/// the completion time of a run that did not finish.
#[derive(Clone, Debug, PartialEq)]
pub enum Column {
    Float(Vec<f64>),
    OptFloat(Vec<Option<f64>>),
    Int(Vec<i64>),
    OptInt(Vec<Option<i64>>),
    Bool(Vec<bool>),
    Str(Vec<String>),
}

impl Column {
    pub fn len(&self) -> usize {
        match self {
            Column::Float(v) => v.len(),
            Column::OptFloat(v) => v.len(),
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
            Column::OptFloat(v) => v[i].map_or(String::new(), float),
            Column::Int(v) => v[i].to_string(),
            Column::OptInt(v) => v[i].map_or(String::new(), |x| x.to_string()),
            Column::Bool(v) => v[i].to_string(),
            Column::Str(v) => v[i].clone(),
        }
    }

    /// The narrowest type every value of a CSV column reads as: integer,
    /// float (a decimal point, an exponent, `inf` or `NaN` anywhere makes
    /// the column float), boolean, else string. Empty cells in an integer
    /// or float column are missing values. A column of only empty cells is
    /// string.
    fn infer(values: Vec<String>) -> Column {
        let filled = || values.iter().filter(|v| !v.is_empty());
        let any = filled().next().is_some();
        if any && values.iter().all(|v| v.is_empty() || v.parse::<i64>().is_ok()) {
            return Column::OptInt(values.iter().map(|v| v.parse().ok()).collect());
        }
        if any && values.iter().all(|v| v.is_empty() || v.parse::<f64>().is_ok()) {
            return Column::OptFloat(values.iter().map(|v| v.parse().ok()).collect());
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
    /// integer and float columns become `OptInt` and `OptFloat`, then plain
    /// `Int` and `Float` when none is missing; a time column (`..._s`) of
    /// only empty cells is `OptFloat`.
    pub fn from_table(t: &Table) -> Columns {
        let mut out = Columns::default();
        for (j, name) in t.header.iter().enumerate() {
            let c = Column::infer(t.rows.iter().map(|r| r[j].clone()).collect());
            let c = match c {
                Column::OptInt(v) if v.iter().all(Option::is_some) => {
                    Column::Int(v.into_iter().flatten().collect())
                }
                Column::OptFloat(v) if v.iter().all(Option::is_some) => {
                    Column::Float(v.into_iter().flatten().collect())
                }
                // Only missing values in a time (`completion_time_s` when no
                // run finished): still a float column.
                Column::Str(v) if name.ends_with("_s") && v.iter().all(String::is_empty) => {
                    Column::OptFloat(vec![None; v.len()])
                }
                c => c,
            };
            out.push(name, c);
        }
        out
    }

    pub fn to_csv(&self) -> String {
        let mut s = csv_line(&self.names);
        for i in 0..self.rows() {
            s.push_str(&csv_line(self.columns.iter().map(|c| c.cell(i))));
        }
        s
    }

    /// Writes CSV, or Parquet when the file name ends in `.parquet`.
    pub fn write(&self, path: &Path) -> Result<(), LabError> {
        if is_parquet(path) {
            self.write_parquet(path)
        } else {
            Ok(output::write(path, self.to_csv().as_bytes())?)
        }
    }

    /// Writes a Parquet file (snappy-compressed, one row group), through a
    /// temporary file and a rename like every other output.
    #[cfg(feature = "parquet")]
    pub fn write_parquet(&self, path: &Path) -> Result<(), LabError> {
        let bytes =
            parquet_io::encode(self).map_err(|e| LabError::new(format!("{}: {e}", path.display())))?;
        Ok(output::write(path, &bytes)?)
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
        // A float column with missing cells (an unfinished run's
        // completion time) stays a float column.
        assert_eq!(infer(&["1.5", ""]), Column::OptFloat(vec![Some(1.5), None]));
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
