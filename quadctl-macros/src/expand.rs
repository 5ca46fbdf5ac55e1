//! From a parsed invocation to the tokens it expands to: the generated module with the spec
//! tracked by `include_bytes!`, or a `compile_error!` per error at the path literal plus a stub
//! module.

use std::path::Path;

use proc_macro2::TokenStream;
use quote::quote;
use syn::{parse_quote, Item, ItemMod};

use crate::input::ControllerInput;
use crate::{backend, message, resolve, stub};

/// Expand one invocation. Never fails: every error becomes a `compile_error!` in the output.
pub fn expand(input: &ControllerInput) -> TokenStream {
    match generate(input) {
        Ok(tokens) => tokens,
        Err(messages) => {
            let span = input.path.span();
            let errors = messages
                .into_iter()
                .map(|m| syn::Error::new(span, m).to_compile_error());
            let stub = stub::module(input);
            quote! { #(#errors)* #stub }
        }
    }
}

/// The module for a good spec, or one message per error.
fn generate(input: &ControllerInput) -> Result<TokenStream, Vec<String>> {
    let written = input.path.value();
    let resolved = resolve::resolve_from_env(&written).map_err(|e| vec![e.to_string()])?;
    let source = read(&resolved).map_err(|e| vec![e])?;
    // `include_bytes!` takes a string literal, so the path must be text.
    let tracked = resolved
        .to_str()
        .ok_or_else(|| vec![message::not_text_path(&resolved)])?;
    let generated = backend::generate(
        &source,
        &written,
        &input.ident.to_string(),
        input.runtime.as_ref(),
    )?;
    let warnings = warnings(input, &generated.warnings);
    Ok(finish(input, generated.module, tracked, warnings))
}

/// Build warnings at the path literal, the stable way a proc macro has: each is the note of a
/// deprecated item that the module uses (`#[allow(deprecated)]` on the module silences them,
/// like any deprecation).
fn warnings(input: &ControllerInput, warnings: &[String]) -> Vec<Item> {
    let span = input.path.span();
    warnings
        .iter()
        .enumerate()
        .flat_map(|(i, w)| {
            let name = quote::format_ident!("__QUADCTL_CLOSED_LOOP_WARNING_{}", i, span = span);
            let note = format!("quadctl: {w}");
            let item: Item = parse_quote! {
                #[deprecated(note = #note)]
                #[allow(non_upper_case_globals, dead_code)]
                const #name: () = ();
            };
            let used: Item = syn::parse2(quote::quote_spanned! {span=> const _: () = #name; })
                .unwrap_or_else(|_| {
                    parse_quote!(
                        const _: () = ();
                    )
                });
            [item, used]
        })
        .collect()
}

fn read(resolved: &Path) -> Result<String, String> {
    let bytes = std::fs::read(resolved).map_err(|e| message::read_error(resolved, &e))?;
    String::from_utf8(bytes).map_err(|e| message::not_utf8(resolved, &e))
}

/// Put the user's attributes and visibility on the generated module and add the tracking
/// constant, whether codegen returned a whole `mod` item or only its items.
fn finish(
    input: &ControllerInput,
    generated: TokenStream,
    resolved: &str,
    warnings: Vec<Item>,
) -> TokenStream {
    let ident = &input.ident;
    let vis = &input.vis;
    // The user's docs first, so their summary line leads; generated items the caller does not
    // use (metadata constants, in a binary or a private module) are not the caller's dead code.
    let mut user_attrs = input.attrs.clone();
    user_attrs.push(parse_quote!(#[allow(dead_code)]));
    // Every generated token carries the call site's span, so span-based lints (a binary minus
    // "on another line" inside an array) misfire on code that is formatted correctly on disk.
    user_attrs.push(parse_quote!(#[allow(clippy::possible_missing_comma)]));
    // An unnamed const: cargo's dep-info then lists the spec, so editing it rebuilds the crate,
    // and nothing is left in the binary or warned about.
    let track: Item = parse_quote! { const _: &[u8] = include_bytes!(#resolved); };
    if let Ok(mut module) = syn::parse2::<ItemMod>(generated.clone()) {
        if let Some((_, items)) = module.content.as_mut() {
            user_attrs.append(&mut module.attrs);
            module.attrs = user_attrs;
            module.vis = vis.clone();
            module.ident = ident.clone();
            items.push(track);
            items.extend(warnings);
            return quote! { #module };
        }
    }
    quote! {
        #(#user_attrs)*
        #vis mod #ident {
            #generated
            #track
            #(#warnings)*
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn input(src: &str) -> ControllerInput {
        syn::parse_str(src).unwrap()
    }

    #[test]
    fn good_spec_gets_user_attrs_first_visibility_and_tracking() {
        let i = input("/// Mine.\npub(crate) mod m = \"x.toml\"");
        let generated = quote! { #[doc = "generated"] pub mod m { pub const A: u8 = 1; } };
        let module: ItemMod =
            syn::parse2(finish(&i, generated, "/abs/x.toml", Vec::new())).unwrap();
        let attrs: Vec<String> = module
            .attrs
            .iter()
            .map(|a| quote!(#a).to_string())
            .collect();
        assert_eq!(attrs.len(), 4, "{attrs:?}");
        assert!(
            attrs[0].contains("Mine.")
                && attrs[1].contains("dead_code")
                && attrs[2].contains("possible_missing_comma")
                && attrs[3].contains("generated"),
            "{attrs:?}"
        );
        assert!(matches!(module.vis, syn::Visibility::Restricted(_)));
        let items = &module.content.unwrap().1;
        let last = items.last().unwrap();
        assert_eq!(
            quote!(#last).to_string(),
            quote!(
                const _: &[u8] = include_bytes!("/abs/x.toml");
            )
            .to_string()
        );
    }

    #[test]
    fn bare_items_are_wrapped_in_the_module() {
        let i = input("mod m = \"x.toml\"");
        let module: ItemMod = syn::parse2(finish(
            &i,
            quote! { pub const A: u8 = 1; },
            "/x.toml",
            Vec::new(),
        ))
        .unwrap();
        assert_eq!(module.ident, "m");
        assert_eq!(module.content.unwrap().1.len(), 2);
    }

    #[test]
    fn every_spec_error_is_a_compile_error_before_one_stub() {
        let i = input("mod bad = \"tests/ui/specs/several.toml\"");
        let file: syn::File = syn::parse2(expand(&i)).unwrap();
        let errors = file
            .items
            .iter()
            .take_while(|item| matches!(item, Item::Macro(_)))
            .count();
        assert_eq!(errors, 3);
        assert_eq!(file.items.len(), 4);
        assert!(matches!(&file.items[3], Item::Mod(m) if m.ident == "bad"));
    }

    #[test]
    fn an_error_is_one_compile_error_then_a_stub_of_the_same_name() {
        let i = input("pub mod gone = \"tests/ui/specs/does-not-exist.toml\"");
        let file: syn::File = syn::parse2(expand(&i)).unwrap();
        assert_eq!(file.items.len(), 2);
        let Item::Macro(error) = &file.items[0] else {
            panic!("the first item is not `compile_error!`")
        };
        let last = error.mac.path.segments.last().map(|s| s.ident.to_string());
        assert_eq!(last.as_deref(), Some("compile_error"));
        assert!(error.mac.tokens.to_string().contains("does-not-exist.toml"));
        let Item::Mod(stub) = &file.items[1] else {
            panic!("the second item is not the stub module")
        };
        assert_eq!(stub.ident, "gone");
        let names: Vec<String> = stub
            .content
            .as_ref()
            .unwrap()
            .1
            .iter()
            .filter_map(|item| match item {
                Item::Fn(f) => Some(f.sig.ident.to_string()),
                Item::Type(t) => Some(t.ident.to_string()),
                _ => None,
            })
            .collect();
        assert!(names.iter().any(|n| n == "controller"), "{names:?}");
        assert!(names.iter().any(|n| n == "Controller"), "{names:?}");
    }
}
