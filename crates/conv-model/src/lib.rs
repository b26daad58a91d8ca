//! conv-model: the checked scenario turned into physical components.

pub mod curves;
pub mod design;
pub mod drive;
pub mod load_sharing;
pub mod modal;
pub mod pipeline;
pub mod programme;
pub mod resistance;
pub mod ring;
pub mod runnable;
pub mod standard;
pub mod statics;
