//! Tokenizer for conditions: numbers, identifiers and operators, each with its byte offset.

use super::ExprError;

/// One token kind.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Tok<'s> {
    Num(f64),
    Ident(&'s str),
    LParen,
    RParen,
    Not,
    And,
    Or,
    Eq,
    Ne,
    Lt,
    Le,
    Gt,
    Ge,
    Plus,
    Minus,
    Star,
    Slash,
    /// End of input (always the last token).
    End,
}

/// A token and where it is in the source.
#[derive(Debug, Clone, Copy)]
pub(super) struct Token<'s> {
    pub tok: Tok<'s>,
    pub start: usize,
    pub end: usize,
}

/// Splits a condition into tokens, ending with [`Tok::End`].
pub(super) fn tokenize(src: &str) -> Result<Vec<Token<'_>>, ExprError> {
    let bytes = src.as_bytes();
    let mut tokens = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        if c.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        let start = i;
        let (tok, len) = if c.is_ascii_digit() || (c == b'.' && next_is_digit(bytes, i + 1)) {
            let len = number_len(bytes, i)?;
            (parse_number(&src[i..i + len], i)?, len)
        } else if c.is_ascii_alphabetic() || c == b'_' {
            let len = bytes[i..]
                .iter()
                .take_while(|b| b.is_ascii_alphanumeric() || **b == b'_')
                .count();
            (Tok::Ident(&src[i..i + len]), len)
        } else {
            operator(src, i)?
        };
        i += len;
        tokens.push(Token { tok, start, end: i });
    }
    tokens.push(Token {
        tok: Tok::End,
        start: src.len(),
        end: src.len(),
    });
    Ok(tokens)
}

fn next_is_digit(bytes: &[u8], i: usize) -> bool {
    bytes.get(i).is_some_and(u8::is_ascii_digit)
}

fn digits(bytes: &[u8], i: usize) -> usize {
    bytes[i..].iter().take_while(|b| b.is_ascii_digit()).count()
}

/// Length of the number literal at `start`: `12`, `1.5`, `.5`, `2e-3`.
fn number_len(bytes: &[u8], start: usize) -> Result<usize, ExprError> {
    let mut i = start + digits(bytes, start);
    if bytes.get(i) == Some(&b'.') {
        i += 1;
        let fraction = digits(bytes, i);
        if fraction == 0 {
            return Err(ExprError::new(i, "expected digits after the decimal point"));
        }
        i += fraction;
    }
    if matches!(bytes.get(i), Some(b'e' | b'E')) {
        i += 1;
        if matches!(bytes.get(i), Some(b'+' | b'-')) {
            i += 1;
        }
        let exponent = digits(bytes, i);
        if exponent == 0 {
            return Err(ExprError::new(i, "expected digits in the exponent"));
        }
        i += exponent;
    }
    if bytes
        .get(i)
        .is_some_and(|b| b.is_ascii_alphabetic() || *b == b'_')
    {
        return Err(ExprError::new(
            i,
            "a number must not run into a name; add a space or an operator",
        ));
    }
    Ok(i - start)
}

fn parse_number(text: &str, offset: usize) -> Result<Tok<'_>, ExprError> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(Tok::Num(v)),
        _ => Err(ExprError::new(
            offset,
            format!("number `{text}` is out of range"),
        )),
    }
}

/// The operator at byte `i`, and its length.
fn operator(src: &str, i: usize) -> Result<(Tok<'_>, usize), ExprError> {
    let rest = &src[i..];
    const TWO: [(&str, Tok<'static>); 6] = [
        ("&&", Tok::And),
        ("||", Tok::Or),
        ("==", Tok::Eq),
        ("!=", Tok::Ne),
        ("<=", Tok::Le),
        (">=", Tok::Ge),
    ];
    if let Some((op, tok)) = TWO.iter().find(|(op, _)| rest.starts_with(op)) {
        return Ok((*tok, op.len()));
    }
    let tok = match rest.as_bytes()[0] {
        b'(' => Tok::LParen,
        b')' => Tok::RParen,
        b'!' => Tok::Not,
        b'<' => Tok::Lt,
        b'>' => Tok::Gt,
        b'+' => Tok::Plus,
        b'-' => Tok::Minus,
        b'*' => Tok::Star,
        b'/' => Tok::Slash,
        b'=' => return Err(ExprError::new(i, "unexpected `=`; compare with `==`")),
        b'&' => return Err(ExprError::new(i, "unexpected `&`; write `&&` for \"and\"")),
        b'|' => return Err(ExprError::new(i, "unexpected `|`; write `||` for \"or\"")),
        _ => {
            let c = rest.chars().next().unwrap_or(' ');
            return Err(ExprError::new(i, format!("unexpected character `{c}`")));
        }
    };
    Ok((tok, 1))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn kinds(src: &str) -> Vec<Tok<'_>> {
        tokenize(src)
            .map(|t| t.into_iter().map(|t| t.tok).collect())
            .unwrap_or_default()
    }

    #[test]
    fn tokens_and_offsets() {
        let tokens = tokenize("gear>=3 && x").unwrap_or_default();
        let got: Vec<_> = tokens.iter().map(|t| (t.tok, t.start, t.end)).collect();
        assert_eq!(
            got,
            [
                (Tok::Ident("gear"), 0, 4),
                (Tok::Ge, 4, 6),
                (Tok::Num(3.0), 6, 7),
                (Tok::And, 8, 10),
                (Tok::Ident("x"), 11, 12),
                (Tok::End, 12, 12),
            ]
        );
    }

    #[test]
    fn numbers_with_decimals_and_exponents() {
        assert_eq!(
            kinds("1.5 .25 2e3 4E-1"),
            [
                Tok::Num(1.5),
                Tok::Num(0.25),
                Tok::Num(2000.0),
                Tok::Num(0.4),
                Tok::End
            ]
        );
    }

    #[test]
    fn lexical_errors_point_at_the_character() {
        let err = |s| tokenize(s).err().map(|e| (e.offset, e.message));
        assert_eq!(err("gear = 3").map(|e| e.0), Some(5));
        assert_eq!(err("a & b").map(|e| e.0), Some(2));
        assert_eq!(err("1. + 2").map(|e| e.0), Some(2));
        assert_eq!(err("2e").map(|e| e.0), Some(2));
        assert_eq!(err("3x").map(|e| e.0), Some(1));
        assert_eq!(
            err("gear # 3"),
            Some((5, "unexpected character `#`".to_string()))
        );
        assert_eq!(err("1e999").map(|e| e.0), Some(0));
    }
}
