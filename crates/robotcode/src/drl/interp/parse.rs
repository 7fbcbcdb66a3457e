//! Lexer, parser and static checks of the DRL subset the backend emits; everything else is
//! refused with `LINE:COL: unsupported <construct>`.
//!
//! The subset is line-based: one statement per line, a `def` header at column 1 followed by a
//! body indented by exactly four spaces. Statements: `NAME = expr`, a call, `pass`. Expressions:
//! a number (optionally negated), a name, a call with positional then keyword arguments.

use std::collections::BTreeMap;

use crate::Error;

/// A 1-based source position.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Pos {
    /// 1-based line.
    pub line: usize,
    /// 1-based column.
    pub col: usize,
}

impl Pos {
    pub(crate) fn unsupported(self, construct: impl Into<String>) -> Error {
        Error::Unsupported {
            line: self.line,
            col: self.col,
            construct: construct.into(),
        }
    }

    pub(crate) fn syntax(self, message: impl Into<String>) -> Error {
        Error::Syntax {
            line: self.line,
            col: self.col,
            message: message.into(),
        }
    }

    pub(crate) fn runtime(self, message: impl Into<String>) -> Error {
        Error::Runtime {
            line: self.line,
            col: self.col,
            message: message.into(),
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Name(String),
    Num(f64),
    LParen,
    RParen,
    Comma,
    Eq,
    Colon,
    Minus,
}

#[derive(Debug, Clone)]
struct Token {
    tok: Tok,
    pos: Pos,
}

/// An expression of the subset.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    /// A number literal (a leading `-` folded in).
    Num(f64, Pos),
    /// A name: a variable, a parameter or a constant (`ON`, `OFF`, `DR_WORLD`, `DR_BASE`,
    /// `None`).
    Name(String, Pos),
    /// A call.
    Call(Call),
}

impl Expr {
    /// Where the expression starts.
    pub fn pos(&self) -> Pos {
        match self {
            Expr::Num(_, pos) | Expr::Name(_, pos) => *pos,
            Expr::Call(call) => call.pos,
        }
    }
}

/// A call `name(positional..., key=value...)`.
#[derive(Debug, Clone, PartialEq)]
pub struct Call {
    /// Called function.
    pub name: String,
    /// Position of the function name.
    pub pos: Pos,
    /// Positional arguments in order.
    pub args: Vec<Expr>,
    /// Keyword arguments in source order (names unique).
    pub kwargs: Vec<Kwarg>,
}

/// A keyword argument `name=value`.
#[derive(Debug, Clone, PartialEq)]
pub struct Kwarg {
    /// The keyword.
    pub name: String,
    /// Position of the keyword.
    pub pos: Pos,
    /// The value.
    pub value: Expr,
}

impl Call {
    /// The keyword argument `name`, if given.
    pub fn kwarg(&self, name: &str) -> Option<&Expr> {
        self.kwargs
            .iter()
            .find(|k| k.name == name)
            .map(|k| &k.value)
    }
}

/// A statement.
#[derive(Debug, Clone, PartialEq)]
pub enum Stmt {
    /// `name = value`.
    Assign {
        /// Target variable.
        name: String,
        /// Position of the target.
        pos: Pos,
        /// Assigned value.
        value: Expr,
    },
    /// A call whose result is discarded.
    Call(Call),
    /// `pass`.
    Pass,
}

/// A function parameter; the only default the subset allows is `None`.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// Parameter name.
    pub name: String,
    /// True for `name=None`.
    pub default_none: bool,
}

/// `def name(params):` and its body.
#[derive(Debug, Clone, PartialEq)]
pub struct Def {
    /// Function name.
    pub name: String,
    /// Position of `def`.
    pub pos: Pos,
    /// Parameters in order.
    pub params: Vec<Param>,
    /// Body statements (at least one).
    pub body: Vec<Stmt>,
}

impl Def {
    /// Number of parameters without a default.
    pub fn required(&self) -> usize {
        self.params.iter().filter(|p| !p.default_none).count()
    }
}

/// A module-level item, executed in order (a `def` binds its name when reached).
#[derive(Debug, Clone, PartialEq)]
pub enum Item {
    /// A module-level statement.
    Stmt(Stmt),
    /// A function definition.
    Def(Def),
}

/// A parsed and statically checked program.
#[derive(Debug, Clone, PartialEq)]
pub struct Program {
    /// Items in source order.
    pub items: Vec<Item>,
}

/// Names with a fixed meaning: they cannot be assigned or defined.
pub const CONSTANTS: &[&str] = &["DR_BASE", "DR_WORLD", "None", "OFF", "ON"];

/// Built-in functions of the subset: (name, positional count, allowed keyword arguments).
pub const BUILTINS: &[(&str, usize, &[&str])] = &[
    ("movel", 1, &["ref", "v", "a"]),
    ("overwrite_user_cart_coord", 2, &["ref"]),
    ("posx", 6, &[]),
    ("set_accx", 2, &[]),
    ("set_digital_output", 2, &[]),
    ("set_tool_digital_output", 2, &[]),
    ("set_user_cart_coord", 1, &["ref"]),
    ("set_velx", 2, &[]),
    ("wait", 1, &[]),
];

fn builtin(name: &str) -> Option<(usize, &'static [&'static str])> {
    BUILTINS
        .iter()
        .find(|(n, _, _)| *n == name)
        .map(|(_, count, kwargs)| (*count, *kwargs))
}

/// What a Python keyword would start, named for the error message; `None` if not a keyword.
fn keyword_construct(name: &str) -> Option<&'static str> {
    Some(match name {
        "import" | "from" => "import statement",
        "if" | "elif" | "else" => "if statement",
        "while" => "while loop",
        "for" => "for loop",
        "lambda" => "lambda expression",
        "return" => "return statement",
        "class" => "class definition",
        "try" | "except" | "finally" => "try statement",
        "raise" => "raise statement",
        "with" => "with statement",
        "global" | "nonlocal" => "global declaration",
        "del" => "del statement",
        "assert" => "assert statement",
        "yield" => "yield expression",
        "async" | "await" => "async construct",
        "break" | "continue" => "loop control",
        "and" | "or" | "not" => "boolean operator",
        "in" | "is" => "comparison operator",
        "as" => "`as` clause",
        "True" | "False" => "boolean literal",
        _ => return None,
    })
}

fn keyword_message(name: &str, construct: &str) -> String {
    format!("{construct} `{name}`")
}

const STRING_PREFIXES: &[&str] = &["b", "br", "f", "fr", "r", "rb", "rf", "u"];

fn lex_line(text: &str, line: usize, start: usize) -> Result<Vec<Token>, Error> {
    let bytes = text.as_bytes();
    let mut tokens: Vec<Token> = Vec::new();
    let mut i = start;
    let pos_at = |i: usize| Pos { line, col: i + 1 };
    while i < bytes.len() {
        let c = bytes[i];
        let pos = pos_at(i);
        match c {
            b' ' => i += 1,
            b'#' => break,
            b'\t' => return Err(pos.unsupported("tab character")),
            b'a'..=b'z' | b'A'..=b'Z' | b'_' => {
                let begin = i;
                while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                    i += 1;
                }
                let name = &text[begin..i];
                if i < bytes.len() && (bytes[i] == b'"' || bytes[i] == b'\'') {
                    let lower = name.to_ascii_lowercase();
                    if STRING_PREFIXES.contains(&lower.as_str()) {
                        return Err(pos.unsupported(if lower.contains('f') {
                            "f-string"
                        } else {
                            "string literal"
                        }));
                    }
                }
                tokens.push(Token {
                    tok: Tok::Name(name.to_string()),
                    pos,
                });
            }
            b'0'..=b'9' => {
                let begin = i;
                while i < bytes.len() && bytes[i].is_ascii_digit() {
                    i += 1;
                }
                let mut is_float = false;
                if i < bytes.len() && bytes[i] == b'.' {
                    is_float = true;
                    i += 1;
                    let fraction = i;
                    while i < bytes.len() && bytes[i].is_ascii_digit() {
                        i += 1;
                    }
                    if i == fraction {
                        return Err(pos.unsupported(format!(
                            "number literal `{}` (digits must follow the point)",
                            &text[begin..i]
                        )));
                    }
                }
                if i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                    let mut end = i;
                    while end < bytes.len()
                        && (bytes[end].is_ascii_alphanumeric() || bytes[end] == b'_')
                    {
                        end += 1;
                    }
                    return Err(pos.unsupported(format!(
                        "number literal `{}` (only decimal digits with an optional fraction)",
                        &text[begin..end]
                    )));
                }
                let literal = &text[begin..i];
                if !is_float && literal.len() > 1 && literal.starts_with('0') {
                    return Err(pos.syntax(format!(
                        "leading zeros in decimal integer literal `{literal}`"
                    )));
                }
                let value: f64 = literal
                    .parse()
                    .map_err(|_| pos.syntax(format!("bad number `{literal}`")))?;
                if !value.is_finite() {
                    return Err(pos.syntax(format!("number `{literal}` is too large")));
                }
                tokens.push(Token {
                    tok: Tok::Num(value),
                    pos,
                });
            }
            b'"' | b'\'' => return Err(pos.unsupported("string literal")),
            b'(' | b')' | b',' | b':' | b'=' | b'-' => {
                let next = bytes.get(i + 1).copied();
                let two = |op: &str, what: &str| pos.unsupported(format!("{what} `{op}`"));
                let tok = match (c, next) {
                    (b'=', Some(b'=')) => return Err(two("==", "comparison operator")),
                    (b':', Some(b'=')) => return Err(two(":=", "assignment expression")),
                    (b'-', Some(b'=')) => return Err(two("-=", "augmented assignment")),
                    (b'-', Some(b'>')) => return Err(two("->", "return annotation")),
                    (b'(', _) => Tok::LParen,
                    (b')', _) => Tok::RParen,
                    (b',', _) => Tok::Comma,
                    (b':', _) => Tok::Colon,
                    (b'=', _) => Tok::Eq,
                    _ => Tok::Minus,
                };
                tokens.push(Token { tok, pos });
                i += 1;
            }
            b'.' => {
                let after_value = matches!(
                    tokens.last().map(|t| &t.tok),
                    Some(Tok::Name(_) | Tok::RParen | Tok::Num(_))
                );
                return Err(pos.unsupported(if after_value {
                    "attribute access `.`"
                } else {
                    "number literal without a leading digit"
                }));
            }
            b'[' | b']' => return Err(pos.unsupported("list or subscript `[`")),
            b'{' | b'}' => return Err(pos.unsupported("dict or set literal `{`")),
            b'@' => {
                return Err(pos.unsupported(if tokens.is_empty() {
                    "decorator `@`"
                } else {
                    "operator `@`"
                }))
            }
            b';' => return Err(pos.unsupported("statement separator `;`")),
            b'\\' => return Err(pos.unsupported("line continuation `\\`")),
            b'+' | b'*' | b'/' | b'%' | b'<' | b'>' | b'!' | b'&' | b'|' | b'^' | b'~' => {
                let op = c as char;
                if bytes.get(i + 1) == Some(&b'=') && !matches!(c, b'<' | b'>' | b'!') {
                    return Err(pos.unsupported(format!("augmented assignment `{op}=`")));
                }
                return Err(pos.unsupported(format!("operator `{op}`")));
            }
            c if c.is_ascii() => return Err(pos.unsupported(format!("character `{}`", c as char))),
            _ => return Err(pos.unsupported("non-ASCII character")),
        }
    }
    // Python would continue an open parenthesis on the next line; the subset does not.
    let mut depth = 0i64;
    for token in &tokens {
        match token.tok {
            Tok::LParen => depth += 1,
            Tok::RParen => depth -= 1,
            _ => {}
        }
    }
    if depth > 0 {
        return Err(
            pos_at(bytes.len()).unsupported("multi-line expression (missing `)` on this line)")
        );
    }
    Ok(tokens)
}

struct Cursor<'a> {
    tokens: &'a [Token],
    index: usize,
    end: Pos,
}

impl<'a> Cursor<'a> {
    fn peek(&self) -> Option<&'a Token> {
        self.tokens.get(self.index)
    }

    fn peek_tok(&self) -> Option<&'a Tok> {
        self.peek().map(|t| &t.tok)
    }

    fn next(&mut self) -> Option<&'a Token> {
        let token = self.tokens.get(self.index);
        if token.is_some() {
            self.index += 1;
        }
        token
    }

    fn pos(&self) -> Pos {
        self.peek().map_or(self.end, |t| t.pos)
    }

    fn expect(&mut self, want: &Tok, what: &str) -> Result<Pos, Error> {
        match self.next() {
            Some(t) if &t.tok == want => Ok(t.pos),
            Some(t) => Err(t
                .pos
                .syntax(format!("expected {what}, found {}", describe(&t.tok)))),
            None => Err(self
                .end
                .syntax(format!("expected {what} before the end of the line"))),
        }
    }

    fn expect_end(&mut self) -> Result<(), Error> {
        match self.peek() {
            None => Ok(()),
            Some(t) => Err(unexpected(t)),
        }
    }
}

fn describe(tok: &Tok) -> String {
    match tok {
        Tok::Name(n) => format!("`{n}`"),
        Tok::Num(_) => "a number".to_string(),
        Tok::LParen => "`(`".to_string(),
        Tok::RParen => "`)`".to_string(),
        Tok::Comma => "`,`".to_string(),
        Tok::Eq => "`=`".to_string(),
        Tok::Colon => "`:`".to_string(),
        Tok::Minus => "`-`".to_string(),
    }
}

/// The error for a token where the statement or expression should have ended.
fn unexpected(token: &Token) -> Error {
    match &token.tok {
        Tok::Minus => token.pos.unsupported("operator `-`"),
        Tok::LParen => token.pos.unsupported("call of a non-function `(`"),
        Tok::Colon => token.pos.unsupported("annotation or slice `:`"),
        Tok::Comma => token.pos.unsupported("tuple `,`"),
        Tok::Name(n) => match keyword_construct(n) {
            Some(construct) => token.pos.unsupported(keyword_message(n, construct)),
            None => token.pos.syntax(format!("unexpected `{n}`")),
        },
        other => token.pos.syntax(format!("unexpected {}", describe(other))),
    }
}

fn parse_expr(cursor: &mut Cursor) -> Result<Expr, Error> {
    let Some(token) = cursor.next() else {
        return Err(cursor
            .end
            .syntax("expected an expression before the end of the line"));
    };
    match &token.tok {
        Tok::Num(v) => Ok(Expr::Num(*v, token.pos)),
        Tok::Minus => match cursor.next() {
            Some(Token {
                tok: Tok::Num(v), ..
            }) => Ok(Expr::Num(-*v, token.pos)),
            _ => Err(token
                .pos
                .unsupported("unary `-` on something other than a number")),
        },
        Tok::Name(name) => {
            if let Some(construct) = keyword_construct(name) {
                return Err(token.pos.unsupported(keyword_message(name, construct)));
            }
            if name == "def" {
                return Err(token.pos.syntax("`def` inside an expression"));
            }
            if cursor.peek_tok() == Some(&Tok::LParen) {
                Ok(Expr::Call(parse_call(cursor, name, token.pos)?))
            } else {
                Ok(Expr::Name(name.clone(), token.pos))
            }
        }
        Tok::LParen => Err(token
            .pos
            .unsupported("parenthesised expression or tuple `(`")),
        other => Err(token
            .pos
            .syntax(format!("expected an expression, found {}", describe(other)))),
    }
}

/// Parses `( args )` after a function name.
fn parse_call(cursor: &mut Cursor, name: &str, pos: Pos) -> Result<Call, Error> {
    cursor.expect(&Tok::LParen, "`(`")?;
    let mut call = Call {
        name: name.to_string(),
        pos,
        args: Vec::new(),
        kwargs: Vec::new(),
    };
    loop {
        if cursor.peek_tok() == Some(&Tok::RParen) {
            cursor.next();
            break;
        }
        let is_kwarg = matches!(cursor.peek_tok(), Some(Tok::Name(_)))
            && cursor.tokens.get(cursor.index + 1).map(|t| &t.tok) == Some(&Tok::Eq);
        if is_kwarg {
            let Some(Token {
                tok: Tok::Name(key),
                pos: key_pos,
            }) = cursor.next()
            else {
                return Err(cursor.pos().syntax("expected a keyword argument"));
            };
            cursor.next();
            let value = parse_expr(cursor)?;
            if call.kwargs.iter().any(|k| &k.name == key) {
                return Err(key_pos.syntax(format!("keyword argument `{key}` repeated")));
            }
            call.kwargs.push(Kwarg {
                name: key.clone(),
                pos: *key_pos,
                value,
            });
        } else {
            let start = cursor.pos();
            let value = parse_expr(cursor)?;
            if !call.kwargs.is_empty() {
                return Err(start.syntax("positional argument follows keyword argument"));
            }
            call.args.push(value);
        }
        match cursor.next() {
            Some(Token {
                tok: Tok::Comma, ..
            }) => {}
            Some(Token {
                tok: Tok::RParen, ..
            }) => break,
            Some(token) => return Err(unexpected(token)),
            None => {
                return Err(cursor
                    .end
                    .unsupported("multi-line expression (missing `)` on this line)"))
            }
        }
    }
    if cursor.peek_tok() == Some(&Tok::LParen) {
        return Err(cursor.pos().unsupported("call of a call result `(`"));
    }
    Ok(call)
}

fn check_bindable(name: &str, pos: Pos, what: &str) -> Result<(), Error> {
    if CONSTANTS.contains(&name) || builtin(name).is_some() {
        return Err(pos.syntax(format!("cannot {what} built-in name `{name}`")));
    }
    if name == "def" || name == "pass" {
        return Err(pos.syntax(format!("cannot {what} keyword `{name}`")));
    }
    if let Some(construct) = keyword_construct(name) {
        return Err(pos.unsupported(keyword_message(name, construct)));
    }
    Ok(())
}

/// Parses one statement (not a `def`) from the tokens of a line.
fn parse_stmt(cursor: &mut Cursor) -> Result<Stmt, Error> {
    let Some(first) = cursor.next() else {
        return Err(cursor.end.syntax("empty statement"));
    };
    let name = match &first.tok {
        Tok::Name(name) => name,
        Tok::Num(_) | Tok::Minus => {
            return Err(first.pos.unsupported("expression statement (not a call)"))
        }
        other => {
            return Err(first
                .pos
                .syntax(format!("a statement cannot start with {}", describe(other))))
        }
    };
    if let Some(construct) = keyword_construct(name) {
        return Err(first.pos.unsupported(keyword_message(name, construct)));
    }
    if name == "pass" {
        cursor.expect_end()?;
        return Ok(Stmt::Pass);
    }
    match cursor.peek_tok() {
        Some(Tok::Eq) => {
            cursor.next();
            check_bindable(name, first.pos, "assign to")?;
            let value = parse_expr(cursor)?;
            if cursor.peek_tok() == Some(&Tok::Eq) {
                return Err(cursor.pos().unsupported("chained assignment `=`"));
            }
            cursor.expect_end()?;
            Ok(Stmt::Assign {
                name: name.clone(),
                pos: first.pos,
                value,
            })
        }
        Some(Tok::LParen) => {
            let call = parse_call(cursor, name, first.pos)?;
            cursor.expect_end()?;
            Ok(Stmt::Call(call))
        }
        None => Err(first.pos.unsupported("expression statement (not a call)")),
        Some(_) => match cursor.peek() {
            Some(token) => Err(unexpected(token)),
            None => Err(first.pos.syntax("incomplete statement")),
        },
    }
}

/// Parses `def name(params):` (the `def` token already consumed).
fn parse_def_header(cursor: &mut Cursor, pos: Pos) -> Result<Def, Error> {
    let name = match cursor.next() {
        Some(Token {
            tok: Tok::Name(name),
            pos: name_pos,
        }) => {
            check_bindable(name, *name_pos, "define")?;
            name.clone()
        }
        Some(token) => {
            return Err(token.pos.syntax(format!(
                "expected a function name, found {}",
                describe(&token.tok)
            )))
        }
        None => return Err(cursor.end.syntax("expected a function name")),
    };
    cursor.expect(&Tok::LParen, "`(` after the function name")?;
    let mut params: Vec<Param> = Vec::new();
    loop {
        match cursor.next() {
            Some(Token {
                tok: Tok::RParen, ..
            }) => break,
            Some(Token {
                tok: Tok::Name(param),
                pos: param_pos,
            }) => {
                check_bindable(param, *param_pos, "use as a parameter the")?;
                if params.iter().any(|p| &p.name == param) {
                    return Err(param_pos.syntax(format!("duplicate parameter `{param}`")));
                }
                let mut default_none = false;
                if cursor.peek_tok() == Some(&Tok::Eq) {
                    cursor.next();
                    match cursor.next() {
                        Some(Token {
                            tok: Tok::Name(n), ..
                        }) if n == "None" => default_none = true,
                        Some(token) => {
                            return Err(token
                                .pos
                                .unsupported("parameter default other than `None`"))
                        }
                        None => return Err(cursor.end.syntax("expected a default value")),
                    }
                } else if params.iter().any(|p| p.default_none) {
                    return Err(param_pos
                        .syntax("parameter without a default follows a parameter with one"));
                }
                params.push(Param {
                    name: param.clone(),
                    default_none,
                });
                match cursor.next() {
                    Some(Token {
                        tok: Tok::Comma, ..
                    }) => {}
                    Some(Token {
                        tok: Tok::RParen, ..
                    }) => break,
                    Some(Token {
                        tok: Tok::Colon,
                        pos,
                    }) => return Err(pos.unsupported("parameter annotation `:`")),
                    Some(token) => return Err(unexpected(token)),
                    None => return Err(cursor.end.syntax("expected `)`")),
                }
            }
            Some(token) => {
                return Err(token.pos.syntax(format!(
                    "expected a parameter name, found {}",
                    describe(&token.tok)
                )))
            }
            None => return Err(cursor.end.syntax("expected `)`")),
        }
    }
    cursor.expect(&Tok::Colon, "`:` after the parameters")?;
    if let Some(token) = cursor.peek() {
        return Err(token.pos.unsupported("statement on the same line as `def`"));
    }
    Ok(Def {
        name,
        pos,
        params,
        body: Vec::new(),
    })
}

/// Parses a whole program and checks it statically (calls of known functions with the right
/// arguments, no duplicate definitions).
pub fn parse_program(source: &str) -> Result<Program, Error> {
    let mut items: Vec<Item> = Vec::new();
    let mut open_def: Option<Def> = None;
    for (index, raw) in source.split('\n').enumerate() {
        let line = index + 1;
        let text = raw.strip_suffix('\r').unwrap_or(raw);
        let indent = text.bytes().take_while(|b| *b == b' ').count();
        let rest = &text[indent..];
        if rest.starts_with('\t') {
            return Err(Pos {
                line,
                col: indent + 1,
            }
            .unsupported("tab indentation"));
        }
        // Blank and comment-only lines do not count for indentation, as in Python.
        let tokens = lex_line(text, line, indent)?;
        if tokens.is_empty() {
            continue;
        }
        let mut cursor = Cursor {
            tokens: &tokens,
            index: 0,
            end: Pos {
                line,
                col: text.len() + 1,
            },
        };
        let start = Pos {
            line,
            col: indent + 1,
        };
        let is_def = matches!(&tokens[0].tok, Tok::Name(n) if n == "def");
        match indent {
            0 => {
                if let Some(def) = open_def.take() {
                    items.push(Item::Def(def));
                }
                if is_def {
                    cursor.next();
                    open_def = Some(parse_def_header(&mut cursor, start)?);
                } else {
                    items.push(Item::Stmt(parse_stmt(&mut cursor)?));
                }
            }
            4 => {
                let Some(def) = open_def.as_mut() else {
                    return Err(start.syntax("unexpected indentation"));
                };
                if is_def {
                    return Err(start.unsupported("nested def"));
                }
                def.body.push(parse_stmt(&mut cursor)?);
            }
            _ => {
                return Err(start.syntax(format!(
                    "indentation of {indent} spaces (the subset indents bodies by 4)"
                )))
            }
        }
    }
    if let Some(def) = open_def.take() {
        items.push(Item::Def(def));
    }
    let program = Program { items };
    check_program(&program)?;
    Ok(program)
}

/// Names bound in the function being checked (its parameters and local assignments):
/// they are values, even when a module-level function has the same name.
type Locals<'a> = [&'a str];

fn check_call(call: &Call, defs: &BTreeMap<&str, &Def>, locals: &Locals) -> Result<(), Error> {
    for arg in &call.args {
        check_expr(arg, defs, locals)?;
    }
    for kwarg in &call.kwargs {
        check_expr(&kwarg.value, defs, locals)?;
    }
    if locals.contains(&call.name.as_str()) {
        return Err(call
            .pos
            .unsupported(format!("call of the variable `{}`", call.name)));
    }
    if let Some((count, allowed)) = builtin(&call.name) {
        for kwarg in &call.kwargs {
            if !allowed.contains(&kwarg.name.as_str()) {
                return Err(kwarg
                    .pos
                    .unsupported(format!("argument `{}=` of {}", kwarg.name, call.name)));
            }
        }
        if call.args.len() != count {
            let shape = match (call.name.as_str(), call.args.len()) {
                ("movel", n) if n > 1 => {
                    "movel with positional speed arguments (use v=, a=, ref=)".to_string()
                }
                ("set_user_cart_coord", 3 | 4) => {
                    "set_user_cart_coord from points or axis vectors (only the posx form)"
                        .to_string()
                }
                ("set_tool_digital_output" | "set_digital_output", 1) => {
                    format!("{} shorthand with one argument", call.name)
                }
                // Other arities may be valid DRL (`set_velx(v)`), but not the emitted subset.
                (name, given) => format!(
                    "{name} with {given} positional argument(s) (the subset passes {count})"
                ),
            };
            return Err(call.pos.unsupported(shape));
        }
        return Ok(());
    }
    let Some(def) = defs.get(call.name.as_str()) else {
        return Err(call.pos.unsupported(format!("function `{}`", call.name)));
    };
    if let Some(kwarg) = call.kwargs.first() {
        return Err(kwarg.pos.unsupported(format!(
            "keyword argument `{}=` to defined function `{}`",
            kwarg.name, call.name
        )));
    }
    if call.args.len() < def.required() || call.args.len() > def.params.len() {
        return Err(call.pos.syntax(format!(
            "`{}` takes {} argument(s), {} given",
            call.name,
            if def.required() == def.params.len() {
                def.params.len().to_string()
            } else {
                format!("{} to {}", def.required(), def.params.len())
            },
            call.args.len()
        )));
    }
    Ok(())
}

fn check_expr(expr: &Expr, defs: &BTreeMap<&str, &Def>, locals: &Locals) -> Result<(), Error> {
    match expr {
        Expr::Call(call) => check_call(call, defs, locals),
        Expr::Name(name, pos)
            if !locals.contains(&name.as_str())
                && (defs.contains_key(name.as_str()) || builtin(name).is_some()) =>
        {
            Err(pos.unsupported(format!("function `{name}` used as a value")))
        }
        _ => Ok(()),
    }
}

fn check_stmt(stmt: &Stmt, defs: &BTreeMap<&str, &Def>, locals: &Locals) -> Result<(), Error> {
    match stmt {
        Stmt::Assign { name, pos, value } => {
            if !locals.contains(&name.as_str()) && defs.contains_key(name.as_str()) {
                return Err(pos.syntax(format!("cannot assign to function `{name}`")));
            }
            check_expr(value, defs, locals)
        }
        Stmt::Call(call) => check_call(call, defs, locals),
        Stmt::Pass => Ok(()),
    }
}

fn check_program(program: &Program) -> Result<(), Error> {
    let mut defs: BTreeMap<&str, &Def> = BTreeMap::new();
    for item in &program.items {
        if let Item::Def(def) = item {
            if def.body.is_empty() {
                return Err(def.pos.syntax(format!(
                    "expected an indented block after `def {}`",
                    def.name
                )));
            }
            if defs.insert(def.name.as_str(), def).is_some() {
                return Err(def
                    .pos
                    .syntax(format!("function `{}` defined twice", def.name)));
            }
        }
    }
    for item in &program.items {
        match item {
            Item::Stmt(stmt) => check_stmt(stmt, &defs, &[])?,
            Item::Def(def) => {
                // Parameters are locals; so is every name assigned in the body (Python scoping).
                let mut locals: Vec<&str> = def.params.iter().map(|p| p.name.as_str()).collect();
                for stmt in &def.body {
                    if let Stmt::Assign { name, .. } = stmt {
                        locals.push(name.as_str());
                    }
                }
                for stmt in &def.body {
                    check_stmt(stmt, &defs, &locals)?;
                }
            }
        }
    }
    Ok(())
}
