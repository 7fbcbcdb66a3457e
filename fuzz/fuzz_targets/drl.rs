#![no_main]
//! Fuzz target: the DRL interpreter must never panic. Parse any text; run what parses on a
//! controller that accepts every command (the interpreter's own statement and call-depth
//! bounds keep each run finite); every error names a line and column inside the input.

use geom::Pose;
use robotcode::drl::interp::{check, run};
use robotcode::{Controller, ControllerError};

/// Accepts everything, counts, keeps nothing: a run of up to a million statements stays cheap.
#[derive(Default)]
struct Counting {
    commands: usize,
}

impl Controller for Counting {
    fn move_linear(
        &mut self,
        world_from_tcp: &Pose,
        speed_m_per_s: f64,
        angular_speed_rad_per_s: f64,
        accel_m_per_s2: f64,
    ) -> Result<(), ControllerError> {
        // Literals are finite and speeds checked positive before a command leaves the
        // interpreter: a NaN here would reach the simulator's integrator.
        let finite = |v: &f64| v.is_finite();
        assert!(
            world_from_tcp.translation.vector.iter().all(finite),
            "{world_from_tcp}"
        );
        assert!(
            world_from_tcp.rotation.coords.iter().all(finite),
            "{world_from_tcp}"
        );
        for value in [speed_m_per_s, angular_speed_rad_per_s, accel_m_per_s2] {
            assert!(value >= 0.0, "speed or acceleration {value}");
        }
        self.commands += 1;
        Ok(())
    }

    fn set_digital_output(
        &mut self,
        _tool: bool,
        _index: u8,
        _on: bool,
    ) -> Result<(), ControllerError> {
        self.commands += 1;
        Ok(())
    }

    fn wait(&mut self, seconds: f64) -> Result<(), ControllerError> {
        assert!(seconds >= 0.0 && seconds.is_finite(), "wait({seconds})");
        self.commands += 1;
        Ok(())
    }
}

libfuzzer_sys::fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let lines = text.split('\n').count();
    let located = |err: &robotcode::InterpError| {
        let Some((line, col)) = err.location() else {
            panic!("interpreter error without a position: {err}");
        };
        assert!(
            (1..=lines).contains(&line),
            "line {line} outside 1..={lines}: {err}"
        );
        let width = text.split('\n').nth(line - 1).map_or(0, str::len);
        assert!(
            (1..=width + 1).contains(&col),
            "column {col} outside 1..={}: {err}",
            width + 1
        );
    };
    if let Err(err) = check(text) {
        located(&err);
        return;
    }
    let mut controller = Counting::default();
    match run(text, &mut controller) {
        Ok(stats) => {
            let sent = stats.moves + stats.digital_outputs + stats.waits;
            assert_eq!(sent, controller.commands, "{stats:?}");
        }
        Err(err) => located(&err),
    }
});
