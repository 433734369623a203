//! # squeal-study
//!
//! The study of a squealing brake end to end, as library calls with typed
//! requests and typed results: where a model comes from ([`source`]); the
//! CEA over μ ([`cea`]); one steady state ([`solve`]) and the μ sweep
//! ([`sweep`]); the steady state over μ × a second parameter ([`map`]); a time integration ([`integrate`]) and its comparison with a
//! steady state ([`compare`], on the kernels of [`comparison`]); the FE brake
//! written out ([`build`]); the paper's §5 study with its report ([`study`]);
//! and the benchmarks ([`bench`](mod@bench)). Every result file is one type of
//! [`results`]; the figures and the HTML page are built with [`report`].

#![allow(clippy::needless_range_loop)]
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod bench;
pub mod build;
pub mod cea;
pub mod compare;
pub mod comparison;
pub mod integrate;
pub mod map;
pub mod report;
pub mod results;
pub mod solve;
pub mod source;
pub mod study;
pub mod sweep;
