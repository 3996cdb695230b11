//! Small arithmetic expressions over parameter names, for linked sweep parameters:
//! `--link damper.equivalent_mass=damper.mass+0.009` sets m2 = m3 + 0.009 kg at every point of
//! a sweep of m3 (paper Table 4).
//!
//! Grammar (usual precedence, `^` binds tightest and to the right, unary minus below it):
//!
//! ```text
//! expr    := term (('+' | '-') term)*
//! term    := unary (('*' | '/') unary)*
//! unary   := ('-' | '+') unary | power
//! power   := primary ('^' unary)?
//! primary := number | name | '(' expr ')'
//! number  := digits ['.' digits] [('e' | 'E') ['+' | '-'] digits]
//! name    := letter (letter | digit | '_' | '.')*     e.g. damper.mass
//! ```
//!
//! Names are looked up when the expression is evaluated; values are in the parameters' own SI
//! units. An expression is at most [`MAX_EXPRESSION_CHARS`] characters long and nests at most
//! [`MAX_NESTING`] deep (parentheses, signs and powers): the parser and the evaluation recurse,
//! and a deeper expression from a command line would overflow the stack.

use thiserror::Error;

/// Longest expression accepted (characters); a link of the paper is a few dozen.
pub const MAX_EXPRESSION_CHARS: usize = 1024;

/// Deepest nesting accepted: parentheses, unary signs and `^` (each level is a recursion of the
/// parser and of the evaluation).
pub const MAX_NESTING: usize = 64;

/// Why an expression could not be parsed or evaluated.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ExpressionError {
    /// The text is not an expression.
    #[error("`{expression}`: {message} at character {position}")]
    Syntax {
        /// The expression.
        expression: String,
        /// 0-based character position.
        position: usize,
        /// What was expected.
        message: String,
    },
    /// A name that has no numeric value.
    #[error("`{expression}`: unknown or non-numeric parameter `{name}`")]
    UnknownName {
        /// The expression.
        expression: String,
        /// The name.
        name: String,
    },
    /// The result is not a finite number (e.g. division by zero).
    #[error("`{expression}` evaluates to {value}, not a finite number")]
    NotFinite {
        /// The expression.
        expression: String,
        /// The result.
        value: f64,
    },
    /// Longer than [`MAX_EXPRESSION_CHARS`].
    #[error(
        "expression {} is {length} characters long; at most {max} are accepted",
        crate::config::shown(.expression)
    )]
    TooLong {
        /// The expression (shown cut).
        expression: String,
        /// Its length (characters).
        length: usize,
        /// The limit.
        max: usize,
    },
    /// Nested deeper than [`MAX_NESTING`].
    #[error(
        "{}: nested more than {max} deep (parentheses, signs and `^`) at character {position}",
        crate::config::shown(.expression)
    )]
    TooDeep {
        /// The expression.
        expression: String,
        /// 0-based character position where the limit was passed.
        position: usize,
        /// The limit.
        max: usize,
    },
    /// A link is not of the form `NAME=EXPR`.
    #[error("link `{given}`: expected NAME=EXPR, e.g. damper.equivalent_mass=damper.mass+0.009")]
    BadLink {
        /// The text given.
        given: String,
    },
}

#[derive(Debug, Clone, PartialEq)]
enum Node {
    Number(f64),
    Name(String),
    Negate(Box<Node>),
    Binary(char, Box<Node>, Box<Node>),
}

/// A parsed expression.
#[derive(Debug, Clone, PartialEq)]
pub struct Expression {
    text: String,
    root: Node,
}

struct Parser<'a> {
    text: &'a str,
    chars: Vec<char>,
    pos: usize,
    /// Current nesting (parentheses, signs, `^`).
    depth: usize,
}

impl Parser<'_> {
    fn error(&self, message: &str) -> ExpressionError {
        ExpressionError::Syntax {
            expression: self.text.to_string(),
            position: self.pos,
            message: message.to_string(),
        }
    }

    /// One level deeper, refused past [`MAX_NESTING`].
    fn nest(&mut self) -> Result<(), ExpressionError> {
        self.depth += 1;
        if self.depth > MAX_NESTING {
            return Err(ExpressionError::TooDeep {
                expression: self.text.to_string(),
                position: self.pos,
                max: MAX_NESTING,
            });
        }
        Ok(())
    }

    fn skip_space(&mut self) {
        while self.chars.get(self.pos).is_some_and(|c| c.is_whitespace()) {
            self.pos += 1;
        }
    }

    fn peek(&mut self) -> Option<char> {
        self.skip_space();
        self.chars.get(self.pos).copied()
    }

    fn expr(&mut self) -> Result<Node, ExpressionError> {
        let mut left = self.term()?;
        while let Some(op @ ('+' | '-')) = self.peek() {
            self.pos += 1;
            left = Node::Binary(op, Box::new(left), Box::new(self.term()?));
        }
        Ok(left)
    }

    fn term(&mut self) -> Result<Node, ExpressionError> {
        let mut left = self.unary()?;
        while let Some(op @ ('*' | '/')) = self.peek() {
            self.pos += 1;
            left = Node::Binary(op, Box::new(left), Box::new(self.unary()?));
        }
        Ok(left)
    }

    fn unary(&mut self) -> Result<Node, ExpressionError> {
        match self.peek() {
            Some(sign @ ('-' | '+')) => {
                self.pos += 1;
                self.nest()?;
                let operand = self.unary()?;
                self.depth -= 1;
                Ok(if sign == '-' {
                    Node::Negate(Box::new(operand))
                } else {
                    operand
                })
            }
            _ => self.power(),
        }
    }

    fn power(&mut self) -> Result<Node, ExpressionError> {
        let base = self.primary()?;
        if self.peek() == Some('^') {
            self.pos += 1;
            self.nest()?;
            let exponent = self.unary()?;
            self.depth -= 1;
            return Ok(Node::Binary('^', Box::new(base), Box::new(exponent)));
        }
        Ok(base)
    }

    fn primary(&mut self) -> Result<Node, ExpressionError> {
        match self.peek() {
            Some('(') => {
                self.pos += 1;
                self.nest()?;
                let inner = self.expr()?;
                if self.peek() != Some(')') {
                    return Err(self.error("expected `)`"));
                }
                self.pos += 1;
                self.depth -= 1;
                Ok(inner)
            }
            Some(c) if c.is_ascii_digit() || c == '.' => self.number(),
            Some(c) if c.is_alphabetic() || c == '_' => {
                let start = self.pos;
                while self
                    .chars
                    .get(self.pos)
                    .is_some_and(|c| c.is_alphanumeric() || *c == '_' || *c == '.')
                {
                    self.pos += 1;
                }
                Ok(Node::Name(self.chars[start..self.pos].iter().collect()))
            }
            Some(_) => Err(self.error("expected a number, a parameter name or `(`")),
            None => Err(self.error("unexpected end; expected a number, a name or `(`")),
        }
    }

    fn number(&mut self) -> Result<Node, ExpressionError> {
        let start = self.pos;
        let digits = |p: &mut Self| {
            let s = p.pos;
            while p.chars.get(p.pos).is_some_and(|c| c.is_ascii_digit()) {
                p.pos += 1;
            }
            p.pos > s
        };
        let mut any = digits(self);
        if self.chars.get(self.pos) == Some(&'.') {
            self.pos += 1;
            any |= digits(self);
        }
        if !any {
            return Err(self.error("expected digits"));
        }
        if matches!(self.chars.get(self.pos), Some('e' | 'E')) {
            let mark = self.pos;
            self.pos += 1;
            if matches!(self.chars.get(self.pos), Some('+' | '-')) {
                self.pos += 1;
            }
            if !digits(self) {
                self.pos = mark;
                return Err(self.error("expected the exponent's digits"));
            }
        }
        let s: String = self.chars[start..self.pos].iter().collect();
        s.parse()
            .map(Node::Number)
            .map_err(|_| self.error("not a number"))
    }
}

impl Expression {
    /// Parses `text` (at most [`MAX_EXPRESSION_CHARS`] characters, nested at most
    /// [`MAX_NESTING`] deep).
    pub fn parse(text: &str) -> Result<Self, ExpressionError> {
        let length = text.chars().count();
        if length > MAX_EXPRESSION_CHARS {
            return Err(ExpressionError::TooLong {
                expression: text.to_string(),
                length,
                max: MAX_EXPRESSION_CHARS,
            });
        }
        let mut p = Parser {
            text,
            chars: text.chars().collect(),
            pos: 0,
            depth: 0,
        };
        let root = p.expr()?;
        if p.peek().is_some() {
            return Err(p.error("unexpected character"));
        }
        Ok(Self {
            text: text.to_string(),
            root,
        })
    }

    /// The text it was parsed from.
    pub fn text(&self) -> &str {
        &self.text
    }

    /// Every name it refers to, in order of appearance.
    pub fn names(&self) -> Vec<String> {
        fn walk(n: &Node, out: &mut Vec<String>) {
            match n {
                Node::Number(_) => {}
                Node::Name(s) => out.push(s.clone()),
                Node::Negate(a) => walk(a, out),
                Node::Binary(_, a, b) => {
                    walk(a, out);
                    walk(b, out);
                }
            }
        }
        let mut out = Vec::new();
        walk(&self.root, &mut out);
        out
    }

    /// Its value, with `lookup` giving the value of each name (`None`: unknown).
    pub fn evaluate(&self, lookup: &dyn Fn(&str) -> Option<f64>) -> Result<f64, ExpressionError> {
        fn eval(
            n: &Node,
            lookup: &dyn Fn(&str) -> Option<f64>,
            text: &str,
        ) -> Result<f64, ExpressionError> {
            Ok(match n {
                Node::Number(x) => *x,
                Node::Name(s) => lookup(s).ok_or_else(|| ExpressionError::UnknownName {
                    expression: text.to_string(),
                    name: s.clone(),
                })?,
                Node::Negate(a) => -eval(a, lookup, text)?,
                Node::Binary(op, a, b) => {
                    let (x, y) = (eval(a, lookup, text)?, eval(b, lookup, text)?);
                    match op {
                        '+' => x + y,
                        '-' => x - y,
                        '*' => x * y,
                        '/' => x / y,
                        _ => x.powf(y),
                    }
                }
            })
        }
        let v = eval(&self.root, lookup, &self.text)?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(ExpressionError::NotFinite {
                expression: self.text.clone(),
                value: v,
            })
        }
    }
}

/// A parameter set from an expression at every sweep point: `NAME=EXPR`.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// Dotted name of the parameter set (e.g. `damper.equivalent_mass`).
    pub parameter: String,
    /// Its expression.
    pub expression: Expression,
}

impl Link {
    /// Parses `NAME=EXPR`.
    pub fn parse(text: &str) -> Result<Self, ExpressionError> {
        let (name, expr) = text
            .split_once('=')
            .filter(|(n, e)| !n.trim().is_empty() && !e.trim().is_empty())
            .ok_or_else(|| ExpressionError::BadLink {
                given: text.to_string(),
            })?;
        Ok(Self {
            parameter: name.trim().to_string(),
            expression: Expression::parse(expr.trim())?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eval(text: &str) -> Result<f64, ExpressionError> {
        Expression::parse(text)?.evaluate(&|n| match n {
            "damper.mass" => Some(0.05),
            "k" => Some(2.0),
            _ => None,
        })
    }

    #[test]
    fn precedence_and_names() {
        assert!((eval("damper.mass+0.009").unwrap() - 0.059).abs() < 1e-15);
        assert_eq!(eval("1 + 2 * 3").unwrap(), 7.0);
        assert_eq!(eval("(1 + 2) * 3").unwrap(), 9.0);
        assert_eq!(eval("-k^2").unwrap(), -4.0);
        assert_eq!(eval("2^3^2").unwrap(), 512.0);
        assert_eq!(eval("1.5e3 / k").unwrap(), 750.0);
        assert_eq!(eval("8 - 2 - 1").unwrap(), 5.0);
    }

    #[test]
    fn errors_say_where() {
        assert!(matches!(
            eval("1 +"),
            Err(ExpressionError::Syntax { position: 3, .. })
        ));
        assert!(matches!(
            eval("2 * (3"),
            Err(ExpressionError::Syntax { .. })
        ));
        assert!(matches!(
            eval("damper.mas + 1"),
            Err(ExpressionError::UnknownName { name, .. }) if name == "damper.mas"
        ));
        assert!(matches!(
            eval("1/0"),
            Err(ExpressionError::NotFinite { .. })
        ));
        assert!(matches!(
            Link::parse("=1"),
            Err(ExpressionError::BadLink { .. })
        ));
        assert!(matches!(eval("1e"), Err(ExpressionError::Syntax { .. })));
    }

    /// Issue 19: 60 000 nested parentheses, 100 000 unary minus signs and a 40 000-term `^`
    /// chain overflowed the stack (the parser recursed without a limit).
    #[test]
    fn deep_or_long_expressions_are_refused_with_the_limit() {
        for (text, what) in [
            (
                format!("{}1{}", "(".repeat(60_000), ")".repeat(60_000)),
                "long",
            ),
            (format!("{}1", "-".repeat(100_000)), "long"),
            (vec!["2"; 40_000].join("^"), "long"),
            (format!("{}1{}", "(".repeat(65), ")".repeat(65)), "deep"),
            (format!("{}1", "-".repeat(65)), "deep"),
            (format!("{}1", "+".repeat(65)), "deep"),
            (vec!["1"; 66].join("^"), "deep"),
        ] {
            let e = Expression::parse(&text).unwrap_err();
            let message = e.to_string();
            match what {
                "long" => {
                    assert!(
                        matches!(
                            e,
                            ExpressionError::TooLong {
                                max: MAX_EXPRESSION_CHARS,
                                ..
                            }
                        ),
                        "{message}"
                    );
                    assert!(message.contains("at most 1024 are accepted"), "{message}");
                }
                _ => {
                    assert!(
                        matches!(
                            e,
                            ExpressionError::TooDeep {
                                max: MAX_NESTING,
                                ..
                            }
                        ),
                        "{message}"
                    );
                    assert!(message.contains("nested more than 64 deep"), "{message}");
                }
            }
            // The expression is echoed cut, not whole.
            assert!(
                message.len() < 200,
                "{} bytes: {message:.200}",
                message.len()
            );
        }
        // At the limits, and a long left-associative chain (no recursion), all parse.
        let deep = format!("{}1{}", "(".repeat(64), ")".repeat(64));
        assert_eq!(eval(&deep).unwrap(), 1.0);
        assert_eq!(eval(&format!("{}1", "-".repeat(64))).unwrap(), 1.0);
        assert_eq!(eval(&vec!["1"; 65].join("^")).unwrap(), 1.0);
        let chain = vec!["1"; 512].join("+");
        assert!(chain.len() <= MAX_EXPRESSION_CHARS);
        assert_eq!(eval(&chain).unwrap(), 512.0);
        // Siblings do not add up: depth is nesting, not count.
        let siblings = vec!["(-(1))"; 100].join("+");
        assert_eq!(eval(&siblings).unwrap(), -100.0);
    }
}
