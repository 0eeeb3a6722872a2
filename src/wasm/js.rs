//! Plain JS values from and to Rust data without a serde-to-JS crate.
//!
//! [`to_js`] is a small serde serializer that builds JS objects, arrays, strings and numbers
//! directly (maps become plain objects, `None` and `()` become `undefined`, enums are externally
//! tagged). The page's two inputs (label objects, model options) are read field by field.

#[cfg(feature = "engine")]
use std::collections::BTreeMap;
use std::fmt;

use js_sys::{Array, Object, Reflect};
use serde::ser::{self, Serialize};
#[cfg(feature = "engine")]
use wasm_bindgen::JsCast;
use wasm_bindgen::JsValue;

use super::set;

/// Method options from the page: `{ method, personRank, actionRank, ridge }` (nulls = the method's).
#[cfg(feature = "engine")]
pub(super) struct PageOptions {
    pub(super) method: Option<String>,
    pub(super) person_rank: Option<usize>,
    pub(super) action_rank: Option<usize>,
    pub(super) ridge: Option<f64>,
}

/// Converts a serializable value (mappings, summaries) into plain JS objects (maps included).
pub(super) fn to_js<T: Serialize + ?Sized>(value: &T) -> JsValue {
    value.serialize(Js).unwrap_or(JsValue::NULL)
}

/// Reads a plain object of strings (`{ person: "a", take: "001" }`).
#[cfg(feature = "engine")]
pub(super) fn string_map(value: &JsValue) -> Result<BTreeMap<String, String>, String> {
    if !value.is_object() {
        return Err("labels must be an object of strings".into());
    }
    let mut out = BTreeMap::new();
    for key in Object::keys(value.unchecked_ref::<Object>()).iter() {
        let name = key.as_string().unwrap_or_default();
        let v = Reflect::get(value, &key).unwrap_or(JsValue::UNDEFINED);
        let Some(text) = v.as_string() else {
            return Err(format!(
                "labels must be an object of strings: '{name}' is not a string"
            ));
        };
        out.insert(name, text);
    }
    Ok(out)
}

/// Reads `{ method, personRank, actionRank, ridge }`; missing, null or undefined fields (or no
/// object at all) are `None`.
#[cfg(feature = "engine")]
pub(super) fn page_options(value: &JsValue) -> Result<PageOptions, String> {
    let field = |name: &str| -> JsValue {
        if value.is_object() {
            Reflect::get(value, &JsValue::from_str(name)).unwrap_or(JsValue::UNDEFINED)
        } else {
            JsValue::UNDEFINED
        }
    };
    let number = |name: &str| -> Result<Option<f64>, String> {
        let v = field(name);
        if v.is_null() || v.is_undefined() {
            return Ok(None);
        }
        v.as_f64()
            .map(Some)
            .ok_or_else(|| format!("bad model options: {name} must be a number"))
    };
    let rank = |name: &str| -> Result<Option<usize>, String> {
        match number(name)? {
            Some(r) if r >= 0.0 && r.fract() == 0.0 && r <= u32::MAX as f64 => Ok(Some(r as usize)),
            Some(_) => Err(format!(
                "bad model options: {name} must be a whole number ≥ 0"
            )),
            None => Ok(None),
        }
    };
    let method = field("method");
    let method = if method.is_null() || method.is_undefined() {
        None
    } else {
        Some(
            method
                .as_string()
                .ok_or("bad model options: method must be a string")?,
        )
    };
    Ok(PageOptions {
        method,
        person_rank: rank("personRank")?,
        action_rank: rank("actionRank")?,
        ridge: number("ridge")?,
    })
}

/// The serializer's error: only custom messages from `Serialize` impls.
#[derive(Debug)]
pub(super) struct JsError(String);

impl fmt::Display for JsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for JsError {}

impl ser::Error for JsError {
    fn custom<T: fmt::Display>(msg: T) -> Self {
        JsError(msg.to_string())
    }
}

/// The serializer: every value becomes a [`JsValue`].
struct Js;

/// An array being filled (sequences, tuples), wrapped in `{ variant: [...] }` for a tuple variant.
struct Seq {
    array: Array,
    variant: Option<&'static str>,
}

/// An object being filled (maps, structs), wrapped in `{ variant: {...} }` for a struct variant.
struct Obj {
    object: JsValue,
    variant: Option<&'static str>,
    key: JsValue,
}

/// Returns `{ variant: value }` (serde's externally tagged enum form).
fn tagged(variant: &str, value: JsValue) -> JsValue {
    let out: JsValue = Object::new().into();
    set(&out, variant, value);
    out
}

impl Seq {
    fn new(variant: Option<&'static str>) -> Seq {
        Seq {
            array: Array::new(),
            variant,
        }
    }

    fn push<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), JsError> {
        self.array.push(&value.serialize(Js)?);
        Ok(())
    }

    fn finish(self) -> Result<JsValue, JsError> {
        let array: JsValue = self.array.into();
        Ok(match self.variant {
            Some(v) => tagged(v, array),
            None => array,
        })
    }
}

impl Obj {
    fn new(variant: Option<&'static str>) -> Obj {
        Obj {
            object: Object::new().into(),
            variant,
            key: JsValue::UNDEFINED,
        }
    }

    fn field<T: Serialize + ?Sized>(&mut self, key: &str, value: &T) -> Result<(), JsError> {
        set(&self.object, key, value.serialize(Js)?);
        Ok(())
    }

    fn finish(self) -> Result<JsValue, JsError> {
        Ok(match self.variant {
            Some(v) => tagged(v, self.object),
            None => self.object,
        })
    }
}

/// Implements serde's four array-like serializer traits for [`Seq`]: each pushes its elements.
macro_rules! seq_traits {
    ($($trait:ident :: $method:ident),*) => {$(
        impl ser::$trait for Seq {
            type Ok = JsValue;
            type Error = JsError;
            fn $method<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), JsError> {
                self.push(value)
            }
            fn end(self) -> Result<JsValue, JsError> {
                self.finish()
            }
        }
    )*};
}

seq_traits!(
    SerializeSeq::serialize_element,
    SerializeTuple::serialize_element,
    SerializeTupleStruct::serialize_field,
    SerializeTupleVariant::serialize_field
);

impl ser::SerializeMap for Obj {
    type Ok = JsValue;
    type Error = JsError;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Result<(), JsError> {
        self.key = key.serialize(Js)?;
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, value: &T) -> Result<(), JsError> {
        let _ = Reflect::set(&self.object, &self.key, &value.serialize(Js)?);
        Ok(())
    }
    fn end(self) -> Result<JsValue, JsError> {
        self.finish()
    }
}

impl ser::SerializeStruct for Obj {
    type Ok = JsValue;
    type Error = JsError;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        key: &'static str,
        value: &T,
    ) -> Result<(), JsError> {
        self.field(key, value)
    }
    fn end(self) -> Result<JsValue, JsError> {
        self.finish()
    }
}

impl ser::SerializeStructVariant for Obj {
    type Ok = JsValue;
    type Error = JsError;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        key: &'static str,
        value: &T,
    ) -> Result<(), JsError> {
        self.field(key, value)
    }
    fn end(self) -> Result<JsValue, JsError> {
        self.finish()
    }
}

impl ser::Serializer for Js {
    type Ok = JsValue;
    type Error = JsError;
    type SerializeSeq = Seq;
    type SerializeTuple = Seq;
    type SerializeTupleStruct = Seq;
    type SerializeTupleVariant = Seq;
    type SerializeMap = Obj;
    type SerializeStruct = Obj;
    type SerializeStructVariant = Obj;

    fn serialize_bool(self, v: bool) -> Result<JsValue, JsError> {
        Ok(JsValue::from_bool(v))
    }
    fn serialize_i8(self, v: i8) -> Result<JsValue, JsError> {
        self.serialize_f64(v.into())
    }
    fn serialize_i16(self, v: i16) -> Result<JsValue, JsError> {
        self.serialize_f64(v.into())
    }
    fn serialize_i32(self, v: i32) -> Result<JsValue, JsError> {
        self.serialize_f64(v.into())
    }
    fn serialize_i64(self, v: i64) -> Result<JsValue, JsError> {
        self.serialize_f64(v as f64)
    }
    fn serialize_u8(self, v: u8) -> Result<JsValue, JsError> {
        self.serialize_f64(v.into())
    }
    fn serialize_u16(self, v: u16) -> Result<JsValue, JsError> {
        self.serialize_f64(v.into())
    }
    fn serialize_u32(self, v: u32) -> Result<JsValue, JsError> {
        self.serialize_f64(v.into())
    }
    fn serialize_u64(self, v: u64) -> Result<JsValue, JsError> {
        self.serialize_f64(v as f64)
    }
    fn serialize_f32(self, v: f32) -> Result<JsValue, JsError> {
        self.serialize_f64(v.into())
    }
    fn serialize_f64(self, v: f64) -> Result<JsValue, JsError> {
        Ok(JsValue::from_f64(v))
    }
    fn serialize_char(self, v: char) -> Result<JsValue, JsError> {
        self.serialize_str(v.encode_utf8(&mut [0; 4]))
    }
    fn serialize_str(self, v: &str) -> Result<JsValue, JsError> {
        Ok(JsValue::from_str(v))
    }
    fn serialize_bytes(self, v: &[u8]) -> Result<JsValue, JsError> {
        Ok(js_sys::Uint8Array::from(v).into())
    }
    fn serialize_none(self) -> Result<JsValue, JsError> {
        Ok(JsValue::UNDEFINED)
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> Result<JsValue, JsError> {
        value.serialize(self)
    }
    fn serialize_unit(self) -> Result<JsValue, JsError> {
        Ok(JsValue::UNDEFINED)
    }
    fn serialize_unit_struct(self, _name: &'static str) -> Result<JsValue, JsError> {
        Ok(JsValue::UNDEFINED)
    }
    fn serialize_unit_variant(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
    ) -> Result<JsValue, JsError> {
        Ok(JsValue::from_str(variant))
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _name: &'static str,
        value: &T,
    ) -> Result<JsValue, JsError> {
        value.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
        value: &T,
    ) -> Result<JsValue, JsError> {
        Ok(tagged(variant, value.serialize(self)?))
    }
    fn serialize_seq(self, _len: Option<usize>) -> Result<Seq, JsError> {
        Ok(Seq::new(None))
    }
    fn serialize_tuple(self, _len: usize) -> Result<Seq, JsError> {
        Ok(Seq::new(None))
    }
    fn serialize_tuple_struct(self, _name: &'static str, _len: usize) -> Result<Seq, JsError> {
        Ok(Seq::new(None))
    }
    fn serialize_tuple_variant(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
        _len: usize,
    ) -> Result<Seq, JsError> {
        Ok(Seq::new(Some(variant)))
    }
    fn serialize_map(self, _len: Option<usize>) -> Result<Obj, JsError> {
        Ok(Obj::new(None))
    }
    fn serialize_struct(self, _name: &'static str, _len: usize) -> Result<Obj, JsError> {
        Ok(Obj::new(None))
    }
    fn serialize_struct_variant(
        self,
        _name: &'static str,
        _index: u32,
        variant: &'static str,
        _len: usize,
    ) -> Result<Obj, JsError> {
        Ok(Obj::new(Some(variant)))
    }
}
