//! A crafted FMU state (issue 37): the input is a model selector byte and a postcard payload,
//! which the target frames as a valid serialized state (magic, format version, length, CRC-32:
//! docs/state-format.md), so that libFuzzer's mutations reach the checks behind the frame. Each
//! input is deserialized into a fresh, initialized instance (Co-Simulation, or for the plant also
//! Model Exchange), set, and run 20 steps with inputs and outputs read, through the FMI 3.0 C
//! functions. A panic anywhere in the FMU (caught at the C ABI, which logs "a panic was caught")
//! aborts the run, so libFuzzer reports it as a crash; AddressSanitizer reports any bad access.
//! The seed corpus holds real states of every model and law (`cargo xtask fuzz` writes it).
#![no_main]

use libfuzzer_sys::fuzz_target;
use spherical_hsmc::fmi::core::me::MeHooks;
use spherical_hsmc::fmi::core::snapshot::{FORMAT_VERSION, MAGIC};
use spherical_hsmc::fmi::fmi3::abi as a;
use spherical_hsmc::fmi::fmi3::types::fmi3Status;
use spherical_hsmc::fmi::Model;
use spherical_hsmc::models::{ArcGuidance, HsmcController, PlanarMotion, SphericalRobot};
use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::ptr::{null, null_mut};

/// The layer's own message when its catch at the C ABI fired: "[name] <function>: internal error
/// (a panic was caught); ...". Matched from the start, since other messages quote input from the
/// state (a GUID), which libFuzzer may make say anything.
fn is_caught_panic(message: &str) -> bool {
    let Some(rest) = message.strip_prefix("[fuzz] fmi3") else { return false };
    let name_end = rest.find(|c: char| !c.is_ascii_alphanumeric()).unwrap_or(rest.len());
    rest[name_end..].starts_with(": internal error (a panic was caught)")
}

unsafe extern "C" fn log(_env: *mut c_void, _status: c_int, _category: *const c_char, message: *const c_char) {
    if message.is_null() {
        return;
    }
    let text = CStr::from_ptr(message).to_string_lossy();
    if is_caught_panic(&text) {
        eprintln!("the FMU panicked: {text}");
        std::process::abort();
    }
}

fn frame(payload: &[u8]) -> Vec<u8> {
    let mut b = Vec::with_capacity(payload.len() + 20);
    b.extend_from_slice(MAGIC);
    b.extend_from_slice(&FORMAT_VERSION.to_le_bytes());
    b.extend_from_slice(&(payload.len() as u32).to_le_bytes());
    b.extend_from_slice(payload);
    let crc = crc32fast::hash(&b);
    b.extend_from_slice(&crc.to_le_bytes());
    b
}

/// `hooks`: the model's Model Exchange functions, as its cdylib passes them (Co-Simulation computes
/// the local derivatives with them); `me`: a Model Exchange instance.
fn run<M: Model + spherical_hsmc::fmi::CoSimulation>(payload: &[u8], hooks: Option<MeHooks<M>>, me: bool) {
    let name = CString::new("fuzz").unwrap();
    let token = CString::new(M::DESCRIPTION.guid).unwrap();
    let bytes = frame(payload);
    // SAFETY: the FMI 3.0 pointer rules: valid strings, the callback, output pointers that live.
    unsafe {
        let i = if me {
            a::instantiate_model_exchange::<M>(name.as_ptr(), token.as_ptr(), null(), 0, 1, null_mut(), Some(log), hooks)
        } else {
            a::instantiate_co_simulation::<M>(name.as_ptr(), token.as_ptr(), null(), 0, 1, 0, 0, null(), 0, null_mut(), Some(log), None, hooks)
        };
        assert!(!i.is_null());
        a::enter_initialization_mode::<M>(i, 0, 0.0, 0.0, 0, 0.0);
        a::exit_initialization_mode::<M>(i);
        let mut s = null_mut();
        if a::deserialize_fmu_state::<M>(i, bytes.as_ptr(), bytes.len(), &mut s) == fmi3Status::fmi3OK && a::set_fmu_state::<M>(i, s) == fmi3Status::fmi3OK {
            let vars = M::DESCRIPTION.variables;
            let inputs: Vec<u32> = vars.iter().filter(|v| format!("{:?}", v.causality) == "Input").map(|v| v.value_reference).collect();
            let reals: Vec<u32> = vars.iter().filter(|v| format!("{:?}", v.var_type) == "Real").map(|v| v.value_reference).collect();
            let mut out = vec![0.0; reals.len()];
            let n = M::DESCRIPTION.states.len();
            let (mut x, mut dx, mut z) = (vec![0.0; n], vec![0.0; n], vec![0.0; M::DESCRIPTION.event_indicators.len()]);
            for k in 0..20 {
                let u = vec![0.1; inputs.len()];
                a::set_float64::<M>(i, inputs.as_ptr(), inputs.len(), u.as_ptr(), u.len());
                if me {
                    a::set_time::<M>(i, k as f64 * 1e-3);
                    a::get_continuous_states::<M>(i, x.as_mut_ptr(), n);
                    a::set_continuous_states::<M>(i, x.as_ptr(), n);
                    a::get_continuous_state_derivatives::<M>(i, dx.as_mut_ptr(), n);
                    a::get_event_indicators::<M>(i, z.as_mut_ptr(), z.len());
                } else {
                    let (mut e, mut t, mut r, mut last) = (0u8, 0u8, 0u8, 0.0);
                    // the restored time: the last successful time of a zero step is refused, so
                    // step from whatever the FMU says its time is by asking for it
                    let mut now = 0.0;
                    let tv = M::DESCRIPTION.time.map(|v| [v]);
                    if let Some(tv) = &tv {
                        a::get_float64::<M>(i, tv.as_ptr(), 1, &mut now, 1);
                    }
                    a::do_step::<M>(i, now, 1e-3, 0, &mut e, &mut t, &mut r, &mut last);
                }
                a::get_float64::<M>(i, reals.as_ptr(), reals.len(), out.as_mut_ptr(), out.len());
            }
        }
        a::free_fmu_state::<M>(i, &mut s);
        a::free_instance::<M>(i);
    }
}

fuzz_target!(|data: &[u8]| {
    let Some((&sel, payload)) = data.split_first() else { return };
    match sel % 5 {
        0 => run::<SphericalRobot>(payload, Some(MeHooks::of()), false),
        1 => run::<SphericalRobot>(payload, Some(MeHooks::of()), true),
        2 => run::<HsmcController>(payload, None, false),
        3 => run::<PlanarMotion>(payload, None, false),
        _ => run::<ArcGuidance>(payload, None, false),
    }
});
