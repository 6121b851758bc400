//! Plant models, one module per model family.

pub mod elastic_joint;
pub mod flexible_link;
pub mod two_segment;
