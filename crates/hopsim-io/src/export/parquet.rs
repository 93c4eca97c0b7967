//! Parquet encoding of typed tables (feature `parquet`): one row group, uncompressed, every
//! column optional (an empty value is a null), its type from its values: `BOOLEAN` for
//! booleans, `INT64` for integers, `DOUBLE` for floats (and for integers mixed with floats,
//! and for a column with no value at all), UTF-8 `BYTE_ARRAY` for text (and any other mix).
//! The bytes depend on the values only, so the same table gives the same file.

use super::ExportError;
use ::parquet::basic::{LogicalType, Repetition, Type as PhysicalType};
use ::parquet::data_type::{BoolType, ByteArray, ByteArrayType, DoubleType, Int64Type};
use ::parquet::file::properties::WriterProperties;
use ::parquet::file::reader::FileReader;
use ::parquet::file::serialized_reader::SerializedFileReader;
use ::parquet::file::writer::SerializedFileWriter;
use ::parquet::record::Field;
use ::parquet::schema::types::Type;
use hopsim_core::table::{Table, Value};
use std::borrow::Cow;
use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

/// The Parquet type of a column.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColumnType {
    /// `BOOLEAN`.
    Bool,
    /// `INT64`.
    Int,
    /// `DOUBLE`.
    Double,
    /// UTF-8 `BYTE_ARRAY`.
    Text,
}

/// The type of a column with these values (see the module's rule).
pub fn column_type<'a>(values: impl Iterator<Item = &'a Value>) -> ColumnType {
    let (mut b, mut i, mut f, mut t) = (false, false, false, false);
    for v in values {
        match v {
            Value::Bool(_) => b = true,
            Value::Int(_) | Value::SignedInt(_) => i = true,
            Value::Float(_) => f = true,
            Value::Text(_) => t = true,
            Value::Empty => {}
        }
    }
    type_of(b, i, f, t)
}

/// The module's rule, from which kinds of value a column holds (booleans, integers,
/// floats, texts).
fn type_of(bools: bool, ints: bool, floats: bool, texts: bool) -> ColumnType {
    match (bools, ints, floats, texts) {
        (true, false, false, false) => ColumnType::Bool,
        (false, true, false, false) => ColumnType::Int,
        (false, _, _, false) => ColumnType::Double,
        _ => ColumnType::Text,
    }
}

fn err(e: impl std::fmt::Display) -> ExportError {
    ExportError::Parquet(e.to_string())
}

/// Parquet bytes of a typed table. Every row must have as many values as the header.
pub fn table_bytes(t: &Table) -> Result<Vec<u8>, ExportError> {
    let mut store = ColumnStore::new(&t.columns);
    store.push(t)?;
    store.bytes()
}

/// A table held column by column in a compact form (a tag byte and eight bytes a value,
/// texts interned), built chunk by chunk, for tables too large to hold as rows of
/// [`Value`]s. [`ColumnStore::bytes`] gives the same bytes as [`table_bytes`] of the whole
/// table (the column types come from all the values).
#[derive(Debug, Clone, Default)]
pub struct ColumnStore {
    names: Vec<Cow<'static, str>>,
    columns: Vec<Column>,
    rows: usize,
}

#[derive(Debug, Clone, Default)]
struct Column {
    tags: Vec<u8>,
    bits: Vec<u64>,
    texts: Vec<Box<str>>,
    ids: HashMap<Box<str>, u64>,
}

const EMPTY: u8 = 0;
const FLOAT: u8 = 1;
const INT: u8 = 2;
const SIGNED: u8 = 3;
const BOOL: u8 = 4;
const TEXT: u8 = 5;

impl Column {
    fn push(&mut self, v: &Value) {
        let (tag, bits) = match v {
            Value::Empty => (EMPTY, 0),
            Value::Float(x) => (FLOAT, x.to_bits()),
            Value::Int(x) => (INT, *x),
            Value::SignedInt(x) => (SIGNED, *x as u64),
            Value::Bool(b) => (BOOL, u64::from(*b)),
            Value::Text(s) => {
                let id = match self.ids.get(s.as_ref()) {
                    Some(&id) => id,
                    None => {
                        let id = self.texts.len() as u64;
                        self.texts.push(s.as_ref().into());
                        self.ids.insert(s.as_ref().into(), id);
                        id
                    }
                };
                (TEXT, id)
            }
        };
        self.tags.push(tag);
        self.bits.push(bits);
    }

    fn value(&self, row: usize) -> Value {
        let b = self.bits[row];
        match self.tags[row] {
            FLOAT => Value::Float(f64::from_bits(b)),
            INT => Value::Int(b),
            SIGNED => Value::SignedInt(b as i64),
            BOOL => Value::Bool(b != 0),
            TEXT => Value::Text(Cow::Owned(self.texts[b as usize].to_string())),
            _ => Value::Empty,
        }
    }

    fn column_type(&self) -> ColumnType {
        let has = |t: u8| self.tags.contains(&t);
        type_of(has(BOOL), has(INT) || has(SIGNED), has(FLOAT), has(TEXT))
    }
}

impl ColumnStore {
    /// An empty store with these columns.
    pub fn new(columns: &[Cow<'static, str>]) -> Self {
        Self {
            names: columns.to_vec(),
            columns: vec![Column::default(); columns.len()],
            rows: 0,
        }
    }

    /// The number of rows pushed.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Appends the rows of `chunk`, whose columns must be the store's.
    pub fn push(&mut self, chunk: &Table) -> Result<(), ExportError> {
        super::check_chunk(&self.names, chunk, self.rows)?;
        for r in &chunk.rows {
            for (c, v) in self.columns.iter_mut().zip(r) {
                c.push(v);
            }
        }
        self.rows += chunk.rows.len();
        Ok(())
    }

    /// The Parquet bytes of the table: one row group, the types of [`column_type`].
    pub fn bytes(&self) -> Result<Vec<u8>, ExportError> {
        let types: Vec<ColumnType> = self.columns.iter().map(Column::column_type).collect();
        let mut fields = Vec::new();
        for (name, ty) in self.names.iter().zip(&types) {
            let (physical, logical) = match ty {
                ColumnType::Bool => (PhysicalType::BOOLEAN, None),
                ColumnType::Int => (PhysicalType::INT64, None),
                ColumnType::Double => (PhysicalType::DOUBLE, None),
                ColumnType::Text => (PhysicalType::BYTE_ARRAY, Some(LogicalType::String)),
            };
            let field = Type::primitive_type_builder(name, physical)
                .with_repetition(Repetition::OPTIONAL)
                .with_logical_type(logical)
                .build()
                .map_err(err)?;
            fields.push(Arc::new(field));
        }
        let schema = Type::group_type_builder("schema")
            .with_fields(fields)
            .build()
            .map_err(err)?;
        let props = WriterProperties::builder()
            .set_created_by(format!("hopsim {}", env!("CARGO_PKG_VERSION")))
            .build();
        let mut w = SerializedFileWriter::new(Vec::new(), Arc::new(schema), Arc::new(props))
            .map_err(err)?;
        let mut rg = w.next_row_group().map_err(err)?;
        let mut c = 0;
        while let Some(mut col) = rg.next_column().map_err(err)? {
            let column = &self.columns[c];
            let ty = types[c];
            // A value is present unless empty or, in a DOUBLE column, not finite.
            let present = |row: usize| match column.tags[row] {
                EMPTY => false,
                FLOAT if ty == ColumnType::Double => f64::from_bits(column.bits[row]).is_finite(),
                _ => true,
            };
            let defs: Vec<i16> = (0..self.rows).map(|r| i16::from(present(r))).collect();
            let rows = (0..self.rows).filter(|&r| present(r));
            match ty {
                ColumnType::Bool => {
                    let v: Vec<bool> = rows.map(|r| column.bits[r] != 0).collect();
                    col.typed::<BoolType>().write_batch(&v, Some(&defs), None)
                }
                ColumnType::Int => {
                    // Only INT and SIGNED values: both are the i64 of their bits.
                    let v: Vec<i64> = rows.map(|r| column.bits[r] as i64).collect();
                    col.typed::<Int64Type>().write_batch(&v, Some(&defs), None)
                }
                ColumnType::Double => {
                    let v: Vec<f64> = rows.filter_map(|r| column.value(r).as_f64()).collect();
                    col.typed::<DoubleType>().write_batch(&v, Some(&defs), None)
                }
                ColumnType::Text => {
                    let v: Vec<ByteArray> = rows
                        .map(|r| ByteArray::from(column.value(r).to_field().as_bytes().to_vec()))
                        .collect();
                    col.typed::<ByteArrayType>()
                        .write_batch(&v, Some(&defs), None)
                }
            }
            .map_err(err)?;
            col.close().map_err(err)?;
            c += 1;
        }
        rg.close().map_err(err)?;
        w.into_inner().map_err(err)
    }
}

/// The table in Parquet bytes written by [`table_bytes`]: `DOUBLE` as floats, `INT64` as
/// signed integers, `BOOLEAN` as booleans, text as text, nulls as empty values.
pub fn read_table(bytes: &[u8]) -> Result<Table, ExportError> {
    let reader = SerializedFileReader::new(bytes::Bytes::copy_from_slice(bytes)).map_err(err)?;
    let schema = reader.metadata().file_metadata().schema_descr();
    let mut t = Table::new(
        schema
            .columns()
            .iter()
            .map(|c| c.name().to_string())
            .collect::<Vec<_>>(),
    );
    for row in reader.get_row_iter(None).map_err(err)? {
        let row = row.map_err(err)?;
        let values = row
            .get_column_iter()
            .map(|(_, f)| match f {
                Field::Null => Ok(Value::Empty),
                Field::Bool(b) => Ok(Value::Bool(*b)),
                Field::Long(x) => Ok(Value::SignedInt(*x)),
                Field::Double(x) => Ok(Value::Float(*x)),
                Field::Str(s) => Ok(Value::Text(s.clone().into())),
                other => Err(err(format!("unexpected value {other}"))),
            })
            .collect::<Result<Vec<_>, _>>()?;
        t.rows.push(values);
    }
    Ok(t)
}

/// The Parquet bytes of the table made of the parts' rows in order (the parts of a
/// sharded table: `(file, bytes, rows)`), after checking that their columns agree and
/// each has `rows` rows; the same bytes as [`table_bytes`] of the whole table.
pub fn concat(parts: &[(&Path, &[u8], usize)]) -> Result<Vec<u8>, ExportError> {
    let mut whole: Option<(Table, &Path)> = None;
    for &(file, bytes, rows) in parts {
        let t = read_table(bytes)
            .map_err(|e| ExportError::Parquet(format!("{}: {e}", file.display())))?;
        if t.rows.len() != rows {
            return Err(ExportError::Parquet(format!(
                "{}: {} rows, expected {rows} (one per cell of its shard): an incomplete part",
                file.display(),
                t.rows.len()
            )));
        }
        match &mut whole {
            None => whole = Some((t, file)),
            Some((w, first)) => {
                if w.columns != t.columns {
                    return Err(ExportError::Parquet(format!(
                        "{}: foreign part: its columns differ from those of {}",
                        file.display(),
                        first.display()
                    )));
                }
                w.rows.extend(t.rows);
            }
        }
    }
    table_bytes(&whole.map(|(t, _)| t).unwrap_or_default())
}
