//! Model instances of the pgdsl DSL and the multimachine power-system plant.

pub mod cases;
pub mod models;
pub mod plant;
