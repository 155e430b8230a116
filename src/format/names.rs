//! Names in the file: materials and defines looked up with a suggestion for
//! a misspelling, and defines that instance themselves refused.

use super::checks::{BuildError, Result, fail};
use super::path::Path;
use super::tree::NodeRef;
use crate::scene::{Node, NodeContent, SceneGraph};
use crate::text::closest;
use std::collections::BTreeMap;

/// Finds a name, suggesting the closest one when it is missing.
pub(super) fn lookup<T: Copy>(
    names: &BTreeMap<String, T>,
    name: &str,
    what: &str,
    path: &Path,
) -> Result<T> {
    if let Some(id) = names.get(name) {
        return Ok(*id);
    }
    let known = if names.is_empty() {
        format!("there are no {what}s")
    } else {
        // A long table is named in part: the message stays a line.
        const SHOWN: usize = 12;
        let list: Vec<String> = names
            .keys()
            .take(SHOWN)
            .map(|n| crate::text::for_terminal(n, crate::text::NAME_CHARS))
            .collect();
        let list: Vec<&str> = list.iter().map(String::as_str).collect();
        let more = names.len().saturating_sub(SHOWN);
        if more > 0 {
            format!("known: {} and {more} more", list.join(", "))
        } else {
            format!("known: {}", super::error::one_of(&list))
        }
    };
    Err(BuildError::Invalid {
        path: path.segments(),
        message: format!(
            "unknown {what} `{}` ({known})",
            crate::text::for_terminal(name, crate::text::NAME_CHARS)
        ),
        suggestion: closest(name, names.keys().map(String::as_str)).map(str::to_owned),
    })
}

/// Refuses a define that instances itself, directly or through other defines,
/// naming the chain.
pub(super) fn check_instance_cycles(
    graph: &SceneGraph,
    defines: &[(&str, NodeRef)],
    define_path: &Path,
) -> Result<()> {
    fn instances(node: &Node, out: &mut Vec<usize>) {
        match &node.content {
            NodeContent::Instance(id) => out.push(id.0 as usize),
            NodeContent::Group(children) | NodeContent::Csg(_, children) => {
                children.iter().for_each(|c| instances(c, out));
            }
            NodeContent::Shape(_) => {}
        }
    }
    let uses: Vec<Vec<usize>> = graph
        .defines
        .iter()
        .map(|def| {
            let mut used = Vec::new();
            instances(def, &mut used);
            used
        })
        .collect();
    let name = |i: usize| defines[i].0;
    // Iterative depth-first search: 0 = unvisited, 1 = on the stack, 2 = done.
    let mut state = vec![0u8; uses.len()];
    for start in 0..uses.len() {
        if state[start] != 0 {
            continue;
        }
        let mut stack: Vec<(usize, usize)> = vec![(start, 0)];
        state[start] = 1;
        while let Some(top) = stack.last_mut() {
            let node = top.0;
            let Some(&target) = uses[node].get(top.1) else {
                state[node] = 2;
                stack.pop();
                continue;
            };
            top.1 += 1;
            match state[target] {
                0 => {
                    state[target] = 1;
                    stack.push((target, 0));
                }
                1 => {
                    let from = stack.iter().position(|(n, _)| *n == target).unwrap_or(0);
                    let mut chain: Vec<&str> =
                        stack[from..].iter().map(|(n, _)| name(*n)).collect();
                    chain.push(name(target));
                    return fail(
                        &define_path.key(name(node)),
                        format!("instance cycle: {}", chain.join(" -> ")),
                    );
                }
                _ => {}
            }
        }
    }
    Ok(())
}
