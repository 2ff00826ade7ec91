//! The engine: runs missions and stores their rows. It knows no study by
//! name: a study hands it a [`plan::Plan`] and reads the folder back.
//!
//! - [`plan`]: configurations, replicates, stable keys, derived seeds, shards;
//! - [`data`]: a results folder's runs and robots read back for a report;
//! - [`exec`]: running a plan (parallel, resumable, by shard) and merging shards;
//! - [`results`]: the results folder's files and the manifest;
//! - [`lock`]: one writer per results folder;
//! - [`series`]: the time series as a table;
//! - [`table`]: a CSV file read back, typed columns as CSV or Parquet (a leaf);
//! - [`export`]: a results folder's CSVs as Parquet.
//!
//! Every file is written by `forage_scenario::output`, the one writer of
//! every forage crate.

pub mod data;
pub mod exec;
pub mod export;
pub mod lock;
pub mod plan;
pub mod results;
pub mod series;
pub mod table;
