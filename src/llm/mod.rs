//! LLM access: prompt templates, the streaming wire protocol, and (to come) providers.
//!
//! Pure pieces only so far: `prompt` (templates), `schema` (the model's JSON Schema for constrained
//! output) and `sse` (incremental Server-Sent Events decoding).

pub mod prompt;
pub mod schema;
pub mod sse;
