//! hopsim-io: what goes in and out of hopsim, apart from figures.
//!
//! [`scenario`] reads and checks TOML scenarios (one table of keys, their meaning and checked
//! values); [`setting`] turns a scenario into the library's settings (model, leg, map);
//! [`param_sweep`] runs a sweep over scenario keys; [`export`] encodes tables as CSV, JSON and
//! Parquet and writes files atomically; [`shard`] plans sharded sweeps and checks their merge.

#![warn(missing_docs)]
// `!(x > 0.0)` is used on purpose: it rejects NaN along with non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod export;
pub mod param_sweep;
pub mod scenario;
pub mod setting;
pub mod shard;
