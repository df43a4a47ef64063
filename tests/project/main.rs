//! Properties of the project itself: the module layers and the README's claims.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod architecture;
mod module_graph;
mod readme;
