//! A strict interpreter of exactly the DRL subset [`crate::drl::emit_module`] emits, driving a
//! [`Controller`]: what the simulator executes is the text a user would load on the robot.
//!
//! Accepted: comments, blank lines, module-level and local `NAME = expr`, `def` with positional
//! parameters (defaults only `=None`) and 4-space bodies, `pass`, calls of defined functions,
//! and the built-ins `posx(6 numbers)`, `movel(target, ref=…[, v=…, a=…])`, `set_velx(v1, v2)`,
//! `set_accx(a1, a2)`, `set_user_cart_coord(posx, ref=…)`, `overwrite_user_cart_coord(id,
//! posx, ref=…)`, `set_tool_digital_output(i, ON|OFF)`, `set_digital_output(i, ON|OFF)`,
//! `wait(s)`; names `ON`, `OFF`, `DR_WORLD`, `DR_BASE`, `None`. Anything else is refused
//! before anything runs, with `LINE:COL: unsupported <construct>`.
//!
//! Controller behaviour reproduced: speeds and accelerations start at 0, so a `movel` before
//! `set_velx`/`set_accx` fails with "Invalid value: vel 0.0"; `set_user_cart_coord` returns
//! ids 101, 102, … and fails after [`MAX_USER_COORDS`] allocations; a `ref` naming an id that
//! was never allocated is an error. `DR_BASE` is treated as the world frame (the simulated
//! cell puts the robot base at the world origin). `movel(…, v=X)` scales the angular speed of
//! `set_velx` by X / linear speed, as the manual says for a single number.

pub mod parse;

use std::collections::BTreeMap;

use geom::Pose;

use crate::{Controller, ControllerError, Error, InterpError};
use geom::pose_from_posx;
use parse::{Call, Def, Expr, Item, Pos, Program, Stmt};

pub use parse::parse_program;

/// User coordinates a program may create before `set_user_cart_coord` fails (the ROS manual's
/// figure for the controller).
pub const MAX_USER_COORDS: usize = 20;
/// Id of the first user coordinate.
pub const FIRST_USER_COORD_ID: u32 = 101;
/// Deepest nesting of calls of defined functions (guards against recursion).
pub const MAX_CALL_DEPTH: usize = 32;
/// Most statements one run executes (guards against call fan-out blowing up).
pub const MAX_STATEMENTS: usize = 1_000_000;

/// What one run did.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RunStats {
    /// Statements executed (module level and in bodies).
    pub statements: usize,
    /// Calls of functions defined in the program.
    pub function_calls: usize,
    /// `movel` commands sent to the controller.
    pub moves: usize,
    /// Digital output commands sent.
    pub digital_outputs: usize,
    /// `wait` commands sent, and their total duration in seconds.
    pub waits: usize,
    /// Total waited time, s.
    pub wait_seconds: f64,
    /// `set_user_cart_coord` allocations.
    pub user_coords_allocated: usize,
    /// `overwrite_user_cart_coord` calls.
    pub user_coord_overwrites: usize,
}

/// A value of the subset.
#[derive(Debug, Clone, PartialEq)]
enum Value {
    Num(f64),
    Posx([f64; 6]),
    OnOff(bool),
    /// `DR_BASE` or `DR_WORLD` (both the world frame here).
    Frame(&'static str),
    None,
}

impl Value {
    fn describe(&self) -> &'static str {
        match self {
            Value::Num(_) => "a number",
            Value::Posx(_) => "a posx",
            Value::OnOff(_) => "ON/OFF",
            Value::Frame(_) => "a reference frame constant",
            Value::None => "None",
        }
    }
}

/// Parses and statically checks `program` without running it.
pub fn check(program: &str) -> Result<(), InterpError> {
    parse_program(program).map(|_| ())
}

/// Runs `program` on `controller`. Nothing runs unless the whole program is in the subset.
pub fn run(program: &str, controller: &mut dyn Controller) -> Result<RunStats, InterpError> {
    let program = parse_program(program)?;
    let mut machine = Machine {
        controller,
        velx: [0.0, 0.0],
        accx: [0.0, 0.0],
        user_coords: Vec::new(),
        globals: BTreeMap::new(),
        defs: BTreeMap::new(),
        stats: RunStats::default(),
        depth: 0,
    };
    machine.run_program(&program)?;
    Ok(machine.stats)
}

struct Machine<'p, 'c> {
    controller: &'c mut dyn Controller,
    /// `set_velx`: mm/s, deg/s.
    velx: [f64; 2],
    /// `set_accx`: mm/s², deg/s².
    accx: [f64; 2],
    /// `world_from_user` of ids 101, 102, ….
    user_coords: Vec<Pose>,
    globals: BTreeMap<String, Value>,
    /// Functions whose `def` has run.
    defs: BTreeMap<&'p str, &'p Def>,
    stats: RunStats,
    depth: usize,
}

type Locals = BTreeMap<String, Value>;

fn number(value: &Value, pos: Pos, what: &str) -> Result<f64, Error> {
    match value {
        Value::Num(v) => Ok(*v),
        other => Err(pos.runtime(format!("{what} must be a number, got {}", other.describe()))),
    }
}

fn integer(value: &Value, pos: Pos, what: &str) -> Result<i64, Error> {
    let v = number(value, pos, what)?;
    if v.fract() == 0.0 && v.abs() < 1e9 {
        Ok(v as i64)
    } else {
        Err(pos.runtime(format!("{what} must be an integer, got {v}")))
    }
}

fn posx(value: &Value, pos: Pos, what: &str) -> Result<[f64; 6], Error> {
    match value {
        Value::Posx(p) => Ok(*p),
        other => Err(pos.runtime(format!("{what} must be a posx, got {}", other.describe()))),
    }
}

impl<'p> Machine<'p, '_> {
    fn tick(&mut self, pos: Pos) -> Result<(), Error> {
        self.stats.statements += 1;
        if self.stats.statements > MAX_STATEMENTS {
            return Err(pos.runtime(format!("more than {MAX_STATEMENTS} statements executed")));
        }
        Ok(())
    }

    fn run_program(&mut self, program: &'p Program) -> Result<(), Error> {
        for item in &program.items {
            match item {
                Item::Def(def) => {
                    self.tick(def.pos)?;
                    self.defs.insert(def.name.as_str(), def);
                }
                Item::Stmt(stmt) => self.exec(stmt, None)?,
            }
        }
        Ok(())
    }

    fn exec(&mut self, stmt: &'p Stmt, mut locals: Option<&mut Locals>) -> Result<(), Error> {
        match stmt {
            Stmt::Pass => Ok(()),
            Stmt::Assign { name, pos, value } => {
                self.tick(*pos)?;
                let value = self.eval(value, locals.as_deref())?;
                match locals.as_deref_mut() {
                    Some(locals) => locals.insert(name.clone(), value),
                    None => self.globals.insert(name.clone(), value),
                };
                Ok(())
            }
            Stmt::Call(call) => {
                self.tick(call.pos)?;
                self.call(call, locals.as_deref()).map(|_| ())
            }
        }
    }

    fn lookup(&self, name: &str, pos: Pos, locals: Option<&Locals>) -> Result<Value, Error> {
        if let Some(value) = locals.and_then(|l| l.get(name)) {
            return Ok(value.clone());
        }
        if let Some(value) = self.globals.get(name) {
            return Ok(value.clone());
        }
        match name {
            "ON" => Ok(Value::OnOff(true)),
            "OFF" => Ok(Value::OnOff(false)),
            "DR_WORLD" => Ok(Value::Frame("DR_WORLD")),
            "DR_BASE" => Ok(Value::Frame("DR_BASE")),
            "None" => Ok(Value::None),
            _ => Err(pos.runtime(format!("name `{name}` is not defined"))),
        }
    }

    fn eval(&mut self, expr: &'p Expr, locals: Option<&Locals>) -> Result<Value, Error> {
        match expr {
            Expr::Num(v, _) => Ok(Value::Num(*v)),
            Expr::Name(name, pos) => self.lookup(name, *pos, locals),
            Expr::Call(call) => self.call(call, locals),
        }
    }

    fn call(&mut self, call: &'p Call, locals: Option<&Locals>) -> Result<Value, Error> {
        let mut args = Vec::with_capacity(call.args.len());
        for arg in &call.args {
            args.push((self.eval(arg, locals)?, arg.pos()));
        }
        let mut kwargs = BTreeMap::new();
        for kwarg in &call.kwargs {
            kwargs.insert(
                kwarg.name.as_str(),
                (self.eval(&kwarg.value, locals)?, kwarg.value.pos()),
            );
        }
        match call.name.as_str() {
            "posx" => {
                let mut values = [0.0; 6];
                for (slot, (value, pos)) in values.iter_mut().zip(&args) {
                    *slot = number(value, *pos, "a posx component")?;
                }
                Ok(Value::Posx(values))
            }
            "set_velx" | "set_accx" => {
                let mut values = [0.0; 2];
                for (slot, (value, pos)) in values.iter_mut().zip(&args) {
                    let v = number(value, *pos, &call.name)?;
                    if v < 0.0 {
                        return Err(pos.runtime(format!("Invalid value: {} {v:?}", call.name)));
                    }
                    *slot = v;
                }
                if call.name == "set_velx" {
                    self.velx = values;
                } else {
                    self.accx = values;
                }
                Ok(Value::None)
            }
            "movel" => self.movel(call, &args, &kwargs),
            "set_user_cart_coord" => {
                let (value, pos) = &args[0];
                let target = posx(value, *pos, "the user coordinate's pose")?;
                self.check_creation_ref(call, &kwargs)?;
                if self.user_coords.len() >= MAX_USER_COORDS {
                    return Err(call.pos.runtime(format!(
                        "set_user_cart_coord: at most {MAX_USER_COORDS} user coordinates \
                         (RC_ERROR_USERCOORD_EXCEED_MAX_NUM); allocate once and use \
                         overwrite_user_cart_coord"
                    )));
                }
                self.user_coords.push(pose_from_posx(target));
                self.stats.user_coords_allocated += 1;
                Ok(Value::Num(
                    f64::from(FIRST_USER_COORD_ID) + (self.user_coords.len() - 1) as f64,
                ))
            }
            "overwrite_user_cart_coord" => {
                let (id_value, id_pos) = &args[0];
                let slot = self.user_coord_slot(id_value, *id_pos)?;
                let (value, pos) = &args[1];
                let target = posx(value, *pos, "the user coordinate's pose")?;
                self.check_creation_ref(call, &kwargs)?;
                self.user_coords[slot] = pose_from_posx(target);
                self.stats.user_coord_overwrites += 1;
                Ok(id_value.clone())
            }
            "set_tool_digital_output" | "set_digital_output" => {
                let tool = call.name == "set_tool_digital_output";
                let (index_value, index_pos) = &args[0];
                let index = integer(index_value, *index_pos, "the output index")?;
                let max = if tool { 6 } else { 16 };
                if !(1..=max).contains(&index) {
                    return Err(index_pos.runtime(format!(
                        "Invalid value: index {index} ({} outputs are 1..{max})",
                        if tool { "flange" } else { "control-box" }
                    )));
                }
                let on = match &args[1] {
                    (Value::OnOff(on), _) => *on,
                    (other, pos) => {
                        return Err(pos.runtime(format!(
                            "the output value must be ON or OFF, got {}",
                            other.describe()
                        )))
                    }
                };
                self.controller
                    .set_digital_output(tool, index as u8, on)
                    .map_err(|error| controller_error(call.pos, error))?;
                self.stats.digital_outputs += 1;
                Ok(Value::None)
            }
            "wait" => {
                let (value, pos) = &args[0];
                let seconds = number(value, *pos, "wait time")?;
                if seconds < 0.0 {
                    return Err(pos.runtime(format!("Invalid value: wait time {seconds:?}")));
                }
                self.controller
                    .wait(seconds)
                    .map_err(|error| controller_error(call.pos, error))?;
                self.stats.waits += 1;
                self.stats.wait_seconds += seconds;
                Ok(Value::None)
            }
            name => self.call_defined(call, name, args),
        }
    }

    fn call_defined(
        &mut self,
        call: &'p Call,
        name: &str,
        args: Vec<(Value, Pos)>,
    ) -> Result<Value, Error> {
        let Some(def) = self.defs.get(name).copied() else {
            return Err(call.pos.runtime(format!(
                "function `{name}` is called before its def has run"
            )));
        };
        if self.depth >= MAX_CALL_DEPTH {
            return Err(call.pos.runtime(format!(
                "calls nested deeper than {MAX_CALL_DEPTH} (recursion?)"
            )));
        }
        let mut locals = Locals::new();
        let mut args = args.into_iter();
        for param in &def.params {
            let value = match args.next() {
                Some((value, _)) => value,
                None if param.default_none => Value::None,
                None => {
                    return Err(call
                        .pos
                        .runtime(format!("missing argument `{}` of `{name}`", param.name)))
                }
            };
            locals.insert(param.name.clone(), value);
        }
        if args.next().is_some() {
            return Err(call.pos.runtime(format!("too many arguments to `{name}`")));
        }
        self.stats.function_calls += 1;
        self.depth += 1;
        let result = def
            .body
            .iter()
            .try_for_each(|stmt| self.exec(stmt, Some(&mut locals)));
        self.depth -= 1;
        result.map(|_| Value::None)
    }

    /// `ref=` of set/overwrite_user_cart_coord: only `DR_BASE` or `DR_WORLD` (default base).
    fn check_creation_ref(
        &self,
        call: &Call,
        kwargs: &BTreeMap<&str, (Value, Pos)>,
    ) -> Result<(), Error> {
        match kwargs.get("ref") {
            None | Some((Value::Frame(_), _)) => Ok(()),
            Some((other, pos)) => Err(pos.runtime(format!(
                "{}: ref must be DR_BASE or DR_WORLD, got {}",
                call.name,
                other.describe()
            ))),
        }
    }

    fn user_coord_slot(&self, value: &Value, pos: Pos) -> Result<usize, Error> {
        let id = integer(value, pos, "a user coordinate id")?;
        let slot = id - i64::from(FIRST_USER_COORD_ID);
        if slot >= 0 && (slot as usize) < self.user_coords.len() {
            Ok(slot as usize)
        } else {
            Err(pos.runtime(format!(
                "unknown user coordinate id {id} (allocated: {})",
                if self.user_coords.is_empty() {
                    "none".to_string()
                } else {
                    format!(
                        "{}..={}",
                        FIRST_USER_COORD_ID,
                        FIRST_USER_COORD_ID as usize + self.user_coords.len() - 1
                    )
                }
            )))
        }
    }

    fn movel(
        &mut self,
        call: &Call,
        args: &[(Value, Pos)],
        kwargs: &BTreeMap<&str, (Value, Pos)>,
    ) -> Result<Value, Error> {
        let (value, pos) = &args[0];
        let target = posx(value, *pos, "the movel target")?;
        let world_from_ref = match kwargs.get("ref") {
            None | Some((Value::Frame(_), _)) => Pose::identity(),
            Some((value, pos)) => self.user_coords[self.user_coord_slot(value, *pos)?],
        };
        let (mut linear, mut angular) = (self.velx[0], self.velx[1]);
        if let Some((value, pos)) = kwargs.get("v") {
            let v = number(value, *pos, "v")?;
            angular = if linear > 0.0 {
                angular * v / linear
            } else {
                v
            };
            linear = v;
        }
        let (mut linear_acc, mut angular_acc) = (self.accx[0], self.accx[1]);
        if let Some((value, pos)) = kwargs.get("a") {
            let a = number(value, *pos, "a")?;
            angular_acc = if linear_acc > 0.0 {
                angular_acc * a / linear_acc
            } else {
                a
            };
            linear_acc = a;
        }
        // The controller's own wording, so a user recognises it.
        if linear <= 0.0 || angular <= 0.0 {
            return Err(call.pos.runtime(format!(
                "Invalid value: vel {:?} (linear {linear:?} mm/s, angular {angular:?} deg/s; \
                 call set_velx before movel)",
                if linear <= 0.0 { linear } else { angular }
            )));
        }
        if linear_acc <= 0.0 || angular_acc <= 0.0 {
            return Err(call.pos.runtime(format!(
                "Invalid value: acc {:?} (linear {linear_acc:?} mm/s^2, angular \
                 {angular_acc:?} deg/s^2; call set_accx before movel)",
                if linear_acc <= 0.0 {
                    linear_acc
                } else {
                    angular_acc
                }
            )));
        }
        let world_from_tcp = world_from_ref * pose_from_posx(target);
        self.controller
            .move_linear(
                &world_from_tcp,
                linear / 1000.0,
                angular.to_radians(),
                linear_acc / 1000.0,
            )
            .map_err(|error| controller_error(call.pos, error))?;
        self.stats.moves += 1;
        Ok(Value::None)
    }
}

fn controller_error(pos: Pos, error: ControllerError) -> Error {
    Error::Controller {
        line: pos.line,
        col: pos.col,
        error,
    }
}

#[cfg(test)]
mod tests;
