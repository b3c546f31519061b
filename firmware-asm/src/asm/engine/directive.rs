//! The directives, by family.

pub(super) mod options;
