//! One module per subcommand.

pub mod bench;
pub mod mix;
pub mod validate;
