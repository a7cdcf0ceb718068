//! One module per subcommand.

pub mod bench;
pub mod bleed1d;
pub mod fit;
pub mod flow;
pub mod invert;
pub mod mix;
pub mod validate;
