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
            Column::OptFloat(v) => (DataType::Float64, true, Arc::new(Float64Array::from(v.clone()))),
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
                if x.null_count() > 0 || batch.schema().field(j).is_nullable() {
                    Column::OptFloat((0..x.len()).map(|i| x.is_valid(i).then(|| x.value(i))).collect())
                } else {
                    Column::Float(x.values().to_vec())
                }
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
        (Column::OptFloat(a), Column::OptFloat(b)) => a.extend(b),
        (Column::Int(a), Column::Int(b)) => a.extend(b),
        (Column::OptInt(a), Column::OptInt(b)) => a.extend(b),
        (Column::Bool(a), Column::Bool(b)) => a.extend(b),
        (Column::Str(a), Column::Str(b)) => a.extend(b),
        // The batches of one file share its schema.
        _ => {}
    }
}
