//! Plan validation: replays a plan on the lifted task step by step.
