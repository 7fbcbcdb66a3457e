//! Plans in the IPC format: one `(action arg …)` per line, `;` comments.
