#![doc = include_str!("../README.md")]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod error;
pub mod frame;
pub mod geometry;
pub mod kernel;

pub use error::{Result, ShellError};
