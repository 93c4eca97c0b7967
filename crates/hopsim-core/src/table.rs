//! Typed tables: rows as `#[derive(Serialize)]` structs or as lists of typed [`Value`]s under
//! named columns, so that every output format (CSV, JSON, arrays) gets the numbers themselves,
//! not their text. The text form of a value (the float format) is defined here, once.

use serde::ser::{self, Impossible, Serialize};
use std::borrow::Cow;
use std::fmt;

/// One typed field of a row.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A float (NaN and infinities are written as empty fields).
    Float(f64),
    /// An unsigned integer.
    Int(u64),
    /// A signed integer.
    SignedInt(i64),
    /// A boolean, written `true` or `false`.
    Bool(bool),
    /// A text field.
    Text(Cow<'static, str>),
    /// No value (an empty field, `null` in JSON).
    Empty,
}

impl Value {
    /// The CSV text of the value (see [`fmt_f64`] for floats).
    pub fn to_field(&self) -> Cow<'_, str> {
        match self {
            Value::Float(v) => Cow::Owned(fmt_f64(*v)),
            Value::Int(v) => Cow::Owned(v.to_string()),
            Value::SignedInt(v) => Cow::Owned(v.to_string()),
            Value::Bool(v) => Cow::Borrowed(if *v { "true" } else { "false" }),
            Value::Text(s) => Cow::Borrowed(s),
            Value::Empty => Cow::Borrowed(""),
        }
    }

    /// The float in the value, if it holds a number.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Value::Float(v) => Some(*v),
            Value::Int(v) => Some(*v as f64),
            Value::SignedInt(v) => Some(*v as f64),
            _ => None,
        }
    }
}

impl From<f64> for Value {
    fn from(v: f64) -> Self {
        Value::Float(v)
    }
}

impl From<usize> for Value {
    fn from(v: usize) -> Self {
        Value::Int(v as u64)
    }
}

impl From<bool> for Value {
    fn from(v: bool) -> Self {
        Value::Bool(v)
    }
}

impl From<&'static str> for Value {
    fn from(v: &'static str) -> Self {
        Value::Text(Cow::Borrowed(v))
    }
}

impl From<String> for Value {
    fn from(v: String) -> Self {
        Value::Text(Cow::Owned(v))
    }
}

impl<T: Into<Value>> From<Option<T>> for Value {
    fn from(v: Option<T>) -> Self {
        v.map_or(Value::Empty, Into::into)
    }
}

/// A float as text: the shortest representation that parses back to the same value; NaN and
/// infinities as an empty field. Plain decimal notation (Rust's `{}`) for magnitudes in
/// `[1e-5, 1e16)` and zero, the shortest exponent form (`{:e}`, e.g. `3.2e-13`) otherwise, so
/// that tiny or huge values do not become hundreds of digits long.
pub fn fmt_f64(v: f64) -> String {
    if !v.is_finite() {
        String::new()
    } else if v == 0.0 {
        // Also for -0.0.
        "0".to_string()
    } else if (1e-5..1e16).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// A table: named columns and rows of typed values, each row as long as the header.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    /// Column names.
    pub columns: Vec<Cow<'static, str>>,
    /// Rows, each with one value per column.
    pub rows: Vec<Vec<Value>>,
}

impl Table {
    /// An empty table with these columns.
    pub fn new<S: Into<Cow<'static, str>>>(columns: impl IntoIterator<Item = S>) -> Self {
        Table {
            columns: columns.into_iter().map(Into::into).collect(),
            rows: Vec::new(),
        }
    }

    /// The table of `rows`, one per struct, the columns named by the struct's fields (in
    /// order, nested structs flattened with `#[serde(flatten)]`). With no rows the columns
    /// come from `T::default()`.
    pub fn from_records<T: Serialize + Default>(rows: &[T]) -> Result<Table, RecordError> {
        // The first row names the columns (a record may leave out an optional column, the
        // same in every row); without rows, the record type's default does.
        let columns = record_columns(rows.first().unwrap_or(&T::default()))?;
        let mut t = Table::new(columns);
        for r in rows {
            t.rows.push(record_values(r)?);
        }
        Ok(t)
    }

    /// The values of the column `name`, if there is one.
    pub fn column(&self, name: &str) -> Option<Vec<&Value>> {
        let i = self.columns.iter().position(|c| c == name)?;
        Some(self.rows.iter().map(|r| &r[i]).collect())
    }
}

/// A struct that cannot be a table row (a field is a sequence or a map).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("not a table row: {0}")]
pub struct RecordError(pub String);

impl ser::Error for RecordError {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        RecordError(msg.to_string())
    }
}

/// The column names of a record (its field names, flattened).
pub fn record_columns<T: Serialize>(row: &T) -> Result<Vec<Cow<'static, str>>, RecordError> {
    let mut c = RowCollector::default();
    row.serialize(&mut c)?;
    Ok(c.names)
}

/// The typed values of a record, in the order of its columns.
pub fn record_values<T: Serialize>(row: &T) -> Result<Vec<Value>, RecordError> {
    let mut c = RowCollector::default();
    row.serialize(&mut c)?;
    Ok(c.values)
}

/// Collects the fields of a struct (or of a map, which is what `#[serde(flatten)]` produces).
#[derive(Default)]
struct RowCollector {
    names: Vec<Cow<'static, str>>,
    values: Vec<Value>,
}

fn unsupported<T>(what: &str) -> Result<T, RecordError> {
    Err(RecordError(format!("a row must be a struct, got {what}")))
}

impl<'a> ser::Serializer for &'a mut RowCollector {
    type Ok = ();
    type Error = RecordError;
    type SerializeSeq = Impossible<(), RecordError>;
    type SerializeTuple = Impossible<(), RecordError>;
    type SerializeTupleStruct = Impossible<(), RecordError>;
    type SerializeTupleVariant = Impossible<(), RecordError>;
    type SerializeMap = MapRow<'a>;
    type SerializeStruct = &'a mut RowCollector;
    type SerializeStructVariant = Impossible<(), RecordError>;

    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Self, RecordError> {
        Ok(self)
    }
    fn serialize_map(self, _: Option<usize>) -> Result<MapRow<'a>, RecordError> {
        Ok(MapRow {
            row: self,
            key: None,
        })
    }
    fn serialize_bool(self, _: bool) -> Result<(), RecordError> {
        unsupported("a bool")
    }
    fn serialize_i8(self, _: i8) -> Result<(), RecordError> {
        unsupported("a number")
    }
    fn serialize_i16(self, _: i16) -> Result<(), RecordError> {
        unsupported("a number")
    }
    fn serialize_i32(self, _: i32) -> Result<(), RecordError> {
        unsupported("a number")
    }
    fn serialize_i64(self, _: i64) -> Result<(), RecordError> {
        unsupported("a number")
    }
    fn serialize_u8(self, _: u8) -> Result<(), RecordError> {
        unsupported("a number")
    }
    fn serialize_u16(self, _: u16) -> Result<(), RecordError> {
        unsupported("a number")
    }
    fn serialize_u32(self, _: u32) -> Result<(), RecordError> {
        unsupported("a number")
    }
    fn serialize_u64(self, _: u64) -> Result<(), RecordError> {
        unsupported("a number")
    }
    fn serialize_f32(self, _: f32) -> Result<(), RecordError> {
        unsupported("a number")
    }
    fn serialize_f64(self, _: f64) -> Result<(), RecordError> {
        unsupported("a number")
    }
    fn serialize_char(self, _: char) -> Result<(), RecordError> {
        unsupported("a char")
    }
    fn serialize_str(self, _: &str) -> Result<(), RecordError> {
        unsupported("a string")
    }
    fn serialize_bytes(self, _: &[u8]) -> Result<(), RecordError> {
        unsupported("bytes")
    }
    fn serialize_none(self) -> Result<(), RecordError> {
        unsupported("an option")
    }
    fn serialize_some<T: ?Sized + Serialize>(self, _: &T) -> Result<(), RecordError> {
        unsupported("an option")
    }
    fn serialize_unit(self) -> Result<(), RecordError> {
        unsupported("a unit")
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<(), RecordError> {
        unsupported("a unit struct")
    }
    fn serialize_unit_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
    ) -> Result<(), RecordError> {
        unsupported("an enum")
    }
    fn serialize_newtype_struct<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        v: &T,
    ) -> Result<(), RecordError> {
        v.serialize(self)
    }
    fn serialize_newtype_variant<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> Result<(), RecordError> {
        unsupported("an enum")
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Self::SerializeSeq, RecordError> {
        unsupported("a sequence")
    }
    fn serialize_tuple(self, _: usize) -> Result<Self::SerializeTuple, RecordError> {
        unsupported("a tuple")
    }
    fn serialize_tuple_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleStruct, RecordError> {
        unsupported("a tuple struct")
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleVariant, RecordError> {
        unsupported("an enum")
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStructVariant, RecordError> {
        unsupported("an enum")
    }
}

impl ser::SerializeStruct for &mut RowCollector {
    type Ok = ();
    type Error = RecordError;
    fn serialize_field<T: ?Sized + Serialize>(
        &mut self,
        key: &'static str,
        value: &T,
    ) -> Result<(), RecordError> {
        self.names.push(Cow::Borrowed(key));
        self.values.push(value.serialize(FieldSerializer)?);
        Ok(())
    }
    fn end(self) -> Result<(), RecordError> {
        Ok(())
    }
}

/// The fields of a flattened struct, as a map: keys are column names.
struct MapRow<'a> {
    row: &'a mut RowCollector,
    key: Option<String>,
}

impl ser::SerializeMap for MapRow<'_> {
    type Ok = ();
    type Error = RecordError;
    fn serialize_key<T: ?Sized + Serialize>(&mut self, key: &T) -> Result<(), RecordError> {
        match key.serialize(FieldSerializer)? {
            Value::Text(s) => {
                self.key = Some(s.into_owned());
                Ok(())
            }
            _ => unsupported("a map with non-text keys"),
        }
    }
    fn serialize_value<T: ?Sized + Serialize>(&mut self, value: &T) -> Result<(), RecordError> {
        let key = self
            .key
            .take()
            .ok_or_else(|| RecordError("a map value without a key".into()))?;
        self.row.names.push(Cow::Owned(key));
        self.row.values.push(value.serialize(FieldSerializer)?);
        Ok(())
    }
    fn end(self) -> Result<(), RecordError> {
        Ok(())
    }
}

/// Serialises one field into a [`Value`].
struct FieldSerializer;

impl ser::Serializer for FieldSerializer {
    type Ok = Value;
    type Error = RecordError;
    type SerializeSeq = Impossible<Value, RecordError>;
    type SerializeTuple = Impossible<Value, RecordError>;
    type SerializeTupleStruct = Impossible<Value, RecordError>;
    type SerializeTupleVariant = Impossible<Value, RecordError>;
    type SerializeMap = Impossible<Value, RecordError>;
    type SerializeStruct = Impossible<Value, RecordError>;
    type SerializeStructVariant = Impossible<Value, RecordError>;

    fn serialize_bool(self, v: bool) -> Result<Value, RecordError> {
        Ok(Value::Bool(v))
    }
    fn serialize_i8(self, v: i8) -> Result<Value, RecordError> {
        Ok(Value::SignedInt(v.into()))
    }
    fn serialize_i16(self, v: i16) -> Result<Value, RecordError> {
        Ok(Value::SignedInt(v.into()))
    }
    fn serialize_i32(self, v: i32) -> Result<Value, RecordError> {
        Ok(Value::SignedInt(v.into()))
    }
    fn serialize_i64(self, v: i64) -> Result<Value, RecordError> {
        Ok(Value::SignedInt(v))
    }
    fn serialize_u8(self, v: u8) -> Result<Value, RecordError> {
        Ok(Value::Int(v.into()))
    }
    fn serialize_u16(self, v: u16) -> Result<Value, RecordError> {
        Ok(Value::Int(v.into()))
    }
    fn serialize_u32(self, v: u32) -> Result<Value, RecordError> {
        Ok(Value::Int(v.into()))
    }
    fn serialize_u64(self, v: u64) -> Result<Value, RecordError> {
        Ok(Value::Int(v))
    }
    fn serialize_f32(self, v: f32) -> Result<Value, RecordError> {
        Ok(Value::Float(v.into()))
    }
    fn serialize_f64(self, v: f64) -> Result<Value, RecordError> {
        Ok(Value::Float(v))
    }
    fn serialize_char(self, v: char) -> Result<Value, RecordError> {
        Ok(Value::Text(Cow::Owned(v.to_string())))
    }
    fn serialize_str(self, v: &str) -> Result<Value, RecordError> {
        Ok(Value::Text(Cow::Owned(v.to_string())))
    }
    fn serialize_bytes(self, _: &[u8]) -> Result<Value, RecordError> {
        unsupported("bytes in a field")
    }
    fn serialize_none(self) -> Result<Value, RecordError> {
        Ok(Value::Empty)
    }
    fn serialize_some<T: ?Sized + Serialize>(self, v: &T) -> Result<Value, RecordError> {
        v.serialize(self)
    }
    fn serialize_unit(self) -> Result<Value, RecordError> {
        Ok(Value::Empty)
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<Value, RecordError> {
        Ok(Value::Empty)
    }
    fn serialize_unit_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
    ) -> Result<Value, RecordError> {
        Ok(Value::Text(Cow::Borrowed(variant)))
    }
    fn serialize_newtype_struct<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        v: &T,
    ) -> Result<Value, RecordError> {
        v.serialize(self)
    }
    fn serialize_newtype_variant<T: ?Sized + Serialize>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> Result<Value, RecordError> {
        unsupported("an enum with data in a field")
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Self::SerializeSeq, RecordError> {
        unsupported("a sequence in a field")
    }
    fn serialize_tuple(self, _: usize) -> Result<Self::SerializeTuple, RecordError> {
        unsupported("a tuple in a field")
    }
    fn serialize_tuple_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleStruct, RecordError> {
        unsupported("a tuple in a field")
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleVariant, RecordError> {
        unsupported("an enum in a field")
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap, RecordError> {
        unsupported("a map in a field")
    }
    fn serialize_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStruct, RecordError> {
        unsupported("a struct in a field (flatten it)")
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStructVariant, RecordError> {
        unsupported("an enum in a field")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Serialize;

    #[derive(Serialize, Default)]
    struct Inner {
        b: Option<f64>,
        #[serde(rename = "K")]
        k: usize,
    }

    #[derive(Serialize, Default)]
    struct Row {
        a: f64,
        name: &'static str,
        #[serde(flatten)]
        inner: Inner,
        ok: bool,
    }

    #[test]
    fn records_give_named_typed_columns() {
        let rows = [Row {
            a: 1.5,
            name: "x",
            inner: Inner { b: None, k: 3 },
            ok: true,
        }];
        let t = Table::from_records(&rows).unwrap();
        assert_eq!(t.columns, ["a", "name", "b", "K", "ok"]);
        assert_eq!(
            t.rows[0],
            vec![
                Value::Float(1.5),
                Value::Text("x".into()),
                Value::Empty,
                Value::Int(3),
                Value::Bool(true)
            ]
        );
        // No rows: the header still comes from the field names.
        let empty = Table::from_records::<Row>(&[]).unwrap();
        assert_eq!(empty.columns.len(), 5);
        assert!(empty.rows.is_empty());
        assert_eq!(t.column("K").unwrap(), vec![&Value::Int(3)]);
    }

    #[test]
    fn field_text_uses_one_float_format() {
        assert_eq!(Value::Float(0.1).to_field(), "0.1");
        assert_eq!(Value::Float(-0.0).to_field(), "0");
        assert_eq!(Value::Float(3.2e-13).to_field(), "3.2e-13");
        assert_eq!(Value::Float(f64::NAN).to_field(), "");
        assert_eq!(Value::Int(7).to_field(), "7");
        assert_eq!(Value::Bool(false).to_field(), "false");
        assert_eq!(Value::Empty.to_field(), "");
    }

    #[test]
    fn sequences_are_not_rows() {
        #[derive(Serialize, Default)]
        struct Bad {
            v: Vec<f64>,
        }
        assert!(record_values(&Bad { v: vec![1.0] }).is_err());
    }
}
