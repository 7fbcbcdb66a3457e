//! Writer of semskill-demo v1 recordings (deterministic formatting).
