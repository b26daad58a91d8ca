//! conv-model: the checked scenario turned into physical components.

pub mod ring;
