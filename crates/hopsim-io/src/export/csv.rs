//! CSV encoding of typed tables and of serialisable records, whole or chunk by chunk.

use super::ExportError;
use hopsim_core::table::{Table, Value};
use serde::Serialize;
use std::io::Write;

/// CSV bytes of a typed table (RFC 4180 quoting, `\n` line ends), each value written by
/// [`Value::to_field`] (the one float format). Every row must have as many fields as the
/// header.
pub fn csv_table(t: &Table) -> Result<Vec<u8>, ExportError> {
    let mut b = CsvBuilder::new(&t.columns)?;
    b.push(t)?;
    b.finish()
}

/// Checks that `chunk` has the columns `columns` and rows as long; `before` rows came first
/// (for the row numbers of the error).
pub(crate) fn check_chunk(
    columns: &[std::borrow::Cow<'static, str>],
    chunk: &Table,
    before: usize,
) -> Result<(), ExportError> {
    if chunk.columns != columns {
        return Err(ExportError::CsvShape {
            row: before + 1,
            got: chunk.columns.len(),
            expected: columns.len(),
        });
    }
    match chunk
        .rows
        .iter()
        .enumerate()
        .find(|(_, r)| r.len() != columns.len())
    {
        Some((i, r)) => Err(ExportError::CsvShape {
            row: before + i + 1,
            got: r.len(),
            expected: columns.len(),
        }),
        None => Ok(()),
    }
}

/// A CSV table written as it is built, into any writer through a buffer: the header, then
/// rows one at a time or a chunk at a time; the same bytes as [`csv_table`] of the whole
/// table, without holding its rows. Into a `Vec<u8>` (the default) it builds the bytes.
pub struct CsvBuilder<W: Write = Vec<u8>> {
    w: csv::Writer<W>,
    columns: Vec<std::borrow::Cow<'static, str>>,
    rows: usize,
}

impl CsvBuilder {
    /// A builder of CSV bytes whose header is `columns`.
    pub fn new(columns: &[std::borrow::Cow<'static, str>]) -> Result<Self, ExportError> {
        Self::into_writer(Vec::new(), columns)
    }
}

impl<W: Write> CsvBuilder<W> {
    /// A builder writing into `out`, whose header is `columns`.
    pub fn into_writer(
        out: W,
        columns: &[std::borrow::Cow<'static, str>],
    ) -> Result<Self, ExportError> {
        let mut w = csv::WriterBuilder::new()
            .terminator(csv::Terminator::Any(b'\n'))
            .buffer_capacity(1 << 16)
            .from_writer(out);
        w.write_record(columns.iter().map(|c| c.as_bytes()))?;
        Ok(Self {
            w,
            columns: columns.to_vec(),
            rows: 0,
        })
    }

    /// Appends one row, which must have one value per column.
    pub fn write_row(&mut self, row: &[Value]) -> Result<(), ExportError> {
        if row.len() != self.columns.len() {
            return Err(ExportError::CsvShape {
                row: self.rows + 1,
                got: row.len(),
                expected: self.columns.len(),
            });
        }
        self.write_checked_row(row)
    }

    /// Appends one row whose length has been checked.
    fn write_checked_row(&mut self, row: &[Value]) -> Result<(), ExportError> {
        for v in row {
            self.w.write_field(v.to_field().as_bytes())?;
        }
        self.w.write_record(None::<&[u8]>)?;
        self.rows += 1;
        Ok(())
    }

    /// Appends the rows of `chunk`, whose columns must be the header's (checked, with every
    /// row's length, before any row is written).
    pub fn push(&mut self, chunk: &Table) -> Result<(), ExportError> {
        check_chunk(&self.columns, chunk, self.rows)?;
        for r in &chunk.rows {
            self.write_checked_row(r)?;
        }
        Ok(())
    }

    /// The number of rows written.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Flushes the buffer and returns the writer (the CSV bytes, for the default writer).
    pub fn finish(self) -> Result<W, ExportError> {
        self.w
            .into_inner()
            .map_err(|e| ExportError::Csv(csv::Error::from(e.into_error())))
    }
}

/// CSV bytes of records (`#[derive(Serialize, Default)]` structs): one column per field.
pub fn csv_records<T: Serialize + Default>(rows: &[T]) -> Result<Vec<u8>, ExportError> {
    csv_table(&Table::from_records(rows)?)
}

/// CSV rows of records written as they come, in the format of [`csv_records`] (the same rows
/// give the same bytes), through a buffer into any writer, so that a long table need not be
/// held in memory. [`CsvRecordWriter::finish`] flushes the buffer.
pub struct CsvRecordWriter<W: Write>(CsvBuilder<W>);

impl<W: Write> CsvRecordWriter<W> {
    /// Writes the header of the record type `T` (its field names, as [`Table::from_records`]
    /// names the columns) to `out`.
    pub fn new<T: Serialize + Default>(out: W) -> Result<Self, ExportError> {
        let columns = hopsim_core::table::record_columns(&T::default())?;
        Ok(CsvRecordWriter(CsvBuilder::into_writer(out, &columns)?))
    }

    /// Writes the header of the records like `example` (its field names, as
    /// [`Table::from_records`] names the columns: a record with optional columns names those
    /// it has) to `out`.
    pub fn like<T: Serialize>(out: W, example: &T) -> Result<Self, ExportError> {
        let columns = hopsim_core::table::record_columns(example)?;
        Ok(CsvRecordWriter(CsvBuilder::into_writer(out, &columns)?))
    }

    /// Writes one record as the next row.
    pub fn write<T: Serialize>(&mut self, row: &T) -> Result<(), ExportError> {
        self.0.write_row(&hopsim_core::table::record_values(row)?)
    }

    /// The number of rows written.
    pub fn rows(&self) -> usize {
        self.0.rows()
    }

    /// Flushes the buffer and returns the writer.
    pub fn finish(self) -> Result<W, ExportError> {
        self.0.finish()
    }
}

/// CSV bytes from a header and rows of typed values.
pub fn csv_bytes(header: &[&str], rows: &[Vec<Value>]) -> Result<Vec<u8>, ExportError> {
    let mut t = Table::new(header.iter().map(|h| h.to_string()));
    t.rows = rows.to_vec();
    csv_table(&t)
}
