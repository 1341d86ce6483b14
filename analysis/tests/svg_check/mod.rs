//! A small XML well-formedness check for the SVG figures: every tag closes in order, every
//! attribute is `name="value"`, the root is `<svg>`; it returns the elements with their
//! attributes and text so tests can count series and look for NaN coordinates.
#![allow(dead_code)]

use std::collections::HashMap;

/// One element.
#[derive(Debug, Clone)]
pub struct El {
    pub name: String,
    pub attrs: HashMap<String, String>,
    pub text: String,
}

/// Parse `s`; Err with a message if it is not well-formed.
pub fn parse(s: &str) -> Result<Vec<El>, String> {
    let b = s.as_bytes();
    let mut i = 0;
    let mut stack: Vec<usize> = Vec::new();
    let mut els: Vec<El> = Vec::new();
    let mut root_seen = false;
    while i < b.len() {
        if b[i] != b'<' {
            let j = s[i..].find('<').map(|d| i + d).unwrap_or(b.len());
            let t = &s[i..j];
            if let Some(&top) = stack.last() {
                els[top].text.push_str(t);
            } else if !t.trim().is_empty() {
                return Err(format!("text outside the root at byte {i}"));
            }
            i = j;
            continue;
        }
        if s[i..].starts_with("<?") {
            i += s[i..].find("?>").ok_or("unterminated <?")? + 2;
            continue;
        }
        if s[i..].starts_with("<!--") {
            i += s[i..].find("-->").ok_or("unterminated comment")? + 3;
            continue;
        }
        let end = i + s[i..].find('>').ok_or("unterminated tag")?;
        let tag = &s[i + 1..end];
        i = end + 1;
        if let Some(name) = tag.strip_prefix('/') {
            let top = stack.pop().ok_or_else(|| format!("closing </{name}> without an open tag"))?;
            if els[top].name != name.trim() {
                return Err(format!("</{}> closes <{}>", name, els[top].name));
            }
            continue;
        }
        let self_closing = tag.ends_with('/');
        let tag = tag.trim_end_matches('/');
        let name_end = tag.find(|c: char| c.is_whitespace()).unwrap_or(tag.len());
        let name = tag[..name_end].to_string();
        if name.is_empty() {
            return Err("empty tag name".into());
        }
        let mut attrs = HashMap::new();
        let mut rest = tag[name_end..].trim_start();
        while !rest.is_empty() {
            let eq = rest.find('=').ok_or_else(|| format!("attribute without value in <{name}>: {rest}"))?;
            let key = rest[..eq].trim().to_string();
            let after = rest[eq + 1..].trim_start();
            let q = after.chars().next().ok_or("missing attribute value")?;
            if q != '"' && q != '\'' {
                return Err(format!("unquoted attribute {key} in <{name}>"));
            }
            let close = after[1..].find(q).ok_or("unterminated attribute value")?;
            if attrs.insert(key.clone(), after[1..1 + close].to_string()).is_some() {
                return Err(format!("duplicate attribute {key} in <{name}>"));
            }
            rest = after[close + 2..].trim_start();
        }
        if stack.is_empty() {
            if root_seen {
                return Err("second root element".into());
            }
            if name != "svg" {
                return Err(format!("root is <{name}>, not <svg>"));
            }
            root_seen = true;
        }
        els.push(El { name, attrs, text: String::new() });
        if !self_closing {
            stack.push(els.len() - 1);
        }
    }
    if !stack.is_empty() {
        return Err(format!("{} unclosed element(s)", stack.len()));
    }
    if !root_seen {
        return Err("no <svg> root".into());
    }
    Ok(els)
}

/// Count elements by name.
pub fn count(els: &[El], name: &str) -> usize {
    els.iter().filter(|e| e.name == name).count()
}

/// Whether any attribute or text holds a NaN or infinite number.
pub fn has_nan(els: &[El]) -> bool {
    let bad = |v: &str| v.contains("NaN") || v.contains("nan") || v.contains("inf");
    els.iter().any(|e| e.attrs.values().any(|v| bad(v)) || (e.name != "text" && bad(&e.text)))
}

/// All text contents.
pub fn texts(els: &[El]) -> Vec<String> {
    els.iter().filter(|e| e.name == "text").map(|e| e.text.trim().to_string()).collect()
}

/// Smallest font size of the SVG in points when the whole figure is printed `print_mm` wide
/// (the paper prints figures at one column, 85 mm, or across the page, 178 mm).
pub fn smallest_pt(els: &[El], print_mm: f64) -> f64 {
    let width: f64 = els[0].attrs["width"].parse().expect("svg width");
    let min_px = els.iter().filter_map(|e| e.attrs.get("font-size")).map(|v| v.trim_end_matches("px").parse::<f64>().expect("font-size")).fold(f64::INFINITY, f64::min);
    min_px / width * print_mm / 25.4 * 72.0
}
