//! Where a spec key is in the source: the spec crate's [`key_position`].

pub use quadctl_spec::key_position;
