//! Streaming reader of semskill-demo v1 recordings and scenes.
