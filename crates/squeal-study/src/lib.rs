//! # squeal-study
//!
//! The study of a squealing brake end to end: the comparison of a harmonic
//! balance with a time integration ([`comparison`]), the figures and the
//! HTML page ([`report`]), and the paper's §5 study ([`study`]).

#![allow(clippy::needless_range_loop)]
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod comparison;
pub mod report;
pub mod study;
