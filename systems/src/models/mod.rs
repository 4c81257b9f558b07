//! Model instances written in the `backstepping!` DSL.
