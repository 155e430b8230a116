//! Nothing but a home for `benches/core.rs`: criterion is a dependency of
//! this package alone, so building and testing strahl never compiles it.
