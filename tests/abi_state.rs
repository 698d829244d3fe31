//! fmi2Reset, FMU states and their serialized form, through the C ABI of both FMUs: rewinds and
//! restores are bit-identical (also in another process), and every damaged or foreign buffer or
//! state pointer is refused.

mod common;
use common::*;
use spherical_hsmc::fmi::core::snapshot::FORMAT_VERSION;
use std::ptr::null_mut;

const H: f64 = 1e-3;
const STEPS: usize = 500; // 0.5 s

fn bits_of(xs: &[f64]) -> Vec<u64> {
    xs.iter().map(|x| x.to_bits()).collect()
}

/// fmi2Reset then a rerun of the closed loop is bit-identical to the first run.
#[test]
fn reset_then_rerun_is_bit_identical() {
    let mut l = Loop::new("reset");
    let first = l.run(STEPS, H);
    // The run moved: the comparison is not between constants.
    assert_ne!(first[0], first[STEPS - 1]);
    l.reset();
    let second = l.run(STEPS, H);
    assert_eq!(first.len(), second.len());
    for (k, (a, b)) in first.iter().zip(&second).enumerate() {
        assert_eq!(a, b, "step {k} differs after fmi2Reset");
    }
    // Reset also from stepComplete mid-run and from terminated.
    let _ = l.run(7, H);
    assert_eq!(l.plant.terminate(), OK);
    l.reset();
    assert_eq!(l.run(STEPS, H), first);
}

/// Reset also restores parameters to their start values.
#[test]
fn reset_restores_start_values() {
    for fmu in every_model() {
        let i = fmu.instance(&format!("{}-reset-start", fmu.model));
        let params: Vec<&Var> = fmu.vars_where(|v| v.ty == Ty::Real && v.is("parameter"));
        let vrs: Vec<u32> = params.iter().map(|v| v.vr).collect();
        let changed: Vec<f64> = params.iter().map(|v| (v.good_value() * 1.25 + 0.01).min(v.max)).collect();
        assert_eq!(i.set_real(&vrs, &changed), OK, "{:?}", i.logs());
        i.init();
        assert_eq!(bits_of(&i.reals(&vrs)), bits_of(&changed));
        assert_eq!(i.reset(), OK);
        i.init();
        let start: Vec<f64> = params.iter().map(|v| v.start.unwrap()).collect();
        assert_eq!(bits_of(&i.reals(&vrs)), bits_of(&start), "{}: fmi2Reset kept parameter values", fmu.model);
    }
}

/// fmi2GetFMUstate mid-run, run on, fmi2SetFMUstate: the rerun is bit-identical.
#[test]
fn get_and_set_fmu_state_rewind_bit_identically() {
    let mut l = Loop::new("rewind");
    let _ = l.run(STEPS / 2, H);
    let at_snapshot = l.outputs();
    let t = l.t;
    let mut sp = l.plant.new_state();
    let mut sc = l.ctrl.new_state();
    let first = l.run(STEPS / 2, H);
    assert_ne!(first.last().unwrap(), &at_snapshot);
    for k in 0..3 {
        assert_eq!(l.plant.set_state(sp), OK, "{:?}", l.plant.logs());
        assert_eq!(l.ctrl.set_state(sc), OK, "{:?}", l.ctrl.logs());
        l.t = t;
        assert_eq!(l.outputs(), at_snapshot, "outputs right after fmi2SetFMUstate (round {k})");
        assert_eq!(l.plant.get_real_status(LAST_SUCCESSFUL_TIME).1.to_bits(), t.to_bits());
        assert_eq!(l.run(STEPS / 2, H), first, "rerun after fmi2SetFMUstate (round {k})");
    }
    // Overwriting a state in place (fmi2GetFMUstate into a non-NULL slot of this instance).
    let now = l.outputs();
    let t_now = l.t;
    assert_eq!(l.plant.get_state(&mut sp), OK);
    assert_eq!(l.ctrl.get_state(&mut sc), OK);
    let next = l.run(10, H);
    assert_eq!(l.plant.set_state(sp), OK);
    assert_eq!(l.ctrl.set_state(sc), OK);
    l.t = t_now;
    assert_eq!(l.outputs(), now);
    assert_eq!(l.run(10, H), next);
    assert_eq!(l.plant.free_state(&mut sp), OK);
    assert_eq!(l.ctrl.free_state(&mut sc), OK);
    assert!(sp.is_null() && sc.is_null(), "fmi2FreeFMUstate sets the pointer to NULL");
}

/// A state taken before initialization restores the instantiated state (and its parameters).
#[test]
fn fmu_state_restores_the_fmi_state_too() {
    for fmu in every_model() {
        let i = fmu.instance(&format!("{}-state-fsm", fmu.model));
        let mut s = i.new_state();
        i.init();
        assert_eq!(i.do_step(0.0, H), OK);
        assert_eq!(i.set_state(s), OK);
        // Back in instantiated: setup is allowed again, doStep is not.
        assert_eq!(i.setup(0.0), OK, "{}: not back in instantiated: {:?}", fmu.model, i.logs());
        assert_eq!(i.enter_init(), OK);
        assert_eq!(i.exit_init(), OK);
        assert_eq!(i.do_step(0.0, H), OK);
        assert_eq!(i.free_state(&mut s), OK);
    }
}

fn serialized(i: &Instance) -> Vec<u8> {
    let mut s = i.new_state();
    let b = i.serialize(s);
    assert_eq!(i.free_state(&mut s), OK);
    b
}

/// Serialize, deserialize into a new state, set it: bit-identical continuation; serialization is
/// deterministic.
#[test]
fn serialized_state_round_trips_in_process() {
    let mut l = Loop::new("serial");
    let _ = l.run(100, H);
    let t = l.t;
    let bp = serialized(&l.plant);
    let bc = serialized(&l.ctrl);
    assert_eq!(bp, serialized(&l.plant), "serializing the same state twice gives the same bytes");
    assert!(bp.starts_with(b"SHSMCFMU"), "header magic");
    let first = l.run(100, H);

    let mut l2 = Loop::new("serial-2");
    let (mut sp, mut sc) = l2.restore(&bp, &bc, t);
    assert_eq!(l2.run(100, H), first);
    // Deserializing into an existing state of the instance overwrites it.
    let other = serialized(&l2.plant);
    assert_eq!(l2.plant.deserialize(&other, &mut sp), OK);
    assert_eq!(l2.plant.free_state(&mut sp), OK);
    assert_eq!(l2.ctrl.free_state(&mut sc), OK);
}

const CHILD_ENV: &str = "ABI_STATE_CHILD_DIR";
const CHILD_STEPS: usize = 200;

/// The parent half: serialize both states mid-run, run on, have a child process restore the
/// states in fresh instances and continue; the outputs must be bit-identical.
#[test]
fn serialized_state_continues_bit_identically_in_another_process() {
    if std::env::var_os(CHILD_ENV).is_some() {
        return; // we are the child: only child_restores_serialized_state runs
    }
    let mut l = Loop::new("parent");
    let _ = l.run(250, H);
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("plant.state"), serialized(&l.plant)).unwrap();
    std::fs::write(dir.path().join("ctrl.state"), serialized(&l.ctrl)).unwrap();
    std::fs::write(dir.path().join("t"), l.t.to_bits().to_string()).unwrap();
    let expected: Vec<u64> = l.run(CHILD_STEPS, H).concat();

    let exe = std::env::current_exe().unwrap();
    // Cross-compiled for aarch64 and run under qemu-user, this binary cannot exec itself (qemu
    // runs only the program it was given): xtask/src/emulated.rs names the emulator to start it
    // with in ABI_CHILD_RUNNER.
    let mut runner = std::env::var("ABI_CHILD_RUNNER").unwrap_or_default().split_whitespace().map(str::to_string).collect::<Vec<_>>().into_iter();
    let mut child = match runner.next() {
        Some(program) => {
            let mut cmd = std::process::Command::new(program);
            cmd.args(runner).arg(&exe);
            cmd
        }
        None => std::process::Command::new(&exe),
    };
    let out = child
        .args(["--exact", "child_restores_serialized_state", "--test-threads=1", "--nocapture"])
        .env(CHILD_ENV, dir.path())
        .output()
        .expect("spawn the test binary as a child");
    assert!(
        out.status.success(),
        "child failed: {}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("1 passed"), "the child test did not run: {stdout}");
    let got: Vec<u64> = std::fs::read_to_string(dir.path().join("outputs"))
        .expect("child wrote its outputs")
        .split_whitespace()
        .map(|s| s.parse().unwrap())
        .collect();
    assert_eq!(got.len(), expected.len());
    assert_eq!(got, expected, "the restored run in the child process differs");
}

/// The child half (does nothing unless started by the parent with ABI_STATE_CHILD_DIR).
#[test]
fn child_restores_serialized_state() {
    let Some(dir) = std::env::var_os(CHILD_ENV) else { return };
    let dir = std::path::PathBuf::from(dir);
    let bp = std::fs::read(dir.join("plant.state")).unwrap();
    let bc = std::fs::read(dir.join("ctrl.state")).unwrap();
    let t = f64::from_bits(std::fs::read_to_string(dir.join("t")).unwrap().trim().parse().unwrap());
    // Fresh, un-initialized instances: the state carries the FMI state (stepComplete) too.
    let p = plant().instance("child-plant");
    let c = controller().instance("child-ctrl");
    let (mut sp, mut sc) = (null_mut(), null_mut());
    assert_eq!(p.deserialize(&bp, &mut sp), OK, "{:?}", p.logs());
    assert_eq!(c.deserialize(&bc, &mut sc), OK, "{:?}", c.logs());
    assert_eq!(p.set_state(sp), OK);
    assert_eq!(c.set_state(sc), OK);
    drop((p, c));
    // Same again inside a Loop (so the coupling code is the parent's).
    let mut l = Loop::new("child");
    let _ = l.restore(&bp, &bc, t);
    let out: Vec<String> = l.run(CHILD_STEPS, H).concat().iter().map(|b| b.to_string()).collect();
    std::fs::write(dir.join("outputs"), out.join("\n")).unwrap();
}

/// Asserts the buffer is refused by fmi2DeSerializeFMUstate with a logged error, and no state is
/// handed out.
fn assert_rejected(i: &Instance, bytes: &[u8], what: &str) {
    let n = i.log_len();
    let mut s = null_mut();
    let r = i.deserialize(bytes, &mut s);
    assert_eq!(r, ERROR, "{}: {what} was accepted", i.fmu.model);
    assert!(s.is_null(), "{}: {what}: a state was handed out", i.fmu.model);
    i.assert_logged_since(n, ERROR, "fmi2DeSerializeFMUstate");
}

#[test]
fn damaged_buffers_are_rejected() {
    for fmu in every_model() {
        let i = fmu.instance(&format!("{}-damaged", fmu.model));
        i.init();
        assert_eq!(i.do_step(0.0, H), OK);
        let good = serialized(&i);
        assert!(good.len() > 20);
        // Deserialization is allowed in the error state, so the refusals can follow each other.
        assert_rejected(&i, &[], "an empty buffer");
        let mut s = null_mut();
        let r = unsafe { (i.api().deserialize_fmu_state)(i.c, std::ptr::null(), 0, &mut s) };
        assert_eq!(r, ERROR, "NULL buffer");
        for len in 0..good.len() {
            assert_rejected(&i, &good[..len], &format!("truncated to {len} bytes"));
        }
        let mut long = good.clone();
        long.push(0);
        assert_rejected(&i, &long, "one extra byte");
        for pos in 0..good.len() {
            for bit in 0..8 {
                let mut b = good.clone();
                b[pos] ^= 1 << bit;
                assert_rejected(&i, &b, &format!("bit {bit} of byte {pos} flipped"));
            }
        }
        // The intact buffer is still accepted, and the instance recovers through it.
        let mut s = null_mut();
        assert_eq!(i.deserialize(&good, &mut s), OK);
        assert_eq!(i.set_state(s), OK);
        assert_eq!(i.do_step(H, H), OK, "{}: restoring a good state leaves the error state", fmu.model);
        assert_eq!(i.free_state(&mut s), OK);
    }
}

/// A buffer with a valid header, length and CRC but a payload of another FMU, or garbage, is
/// refused too (the GUID inside the payload is checked).
#[test]
fn states_of_the_other_fmu_are_rejected() {
    let (p, c) = (plant(), controller());
    let ip = p.instance("cross-plant");
    let ic = c.instance("cross-ctrl");
    ip.init();
    ic.init();
    let bp = serialized(&ip);
    let bc = serialized(&ic);
    assert_rejected(&ic, &bp, "a plant state in the controller");
    assert_rejected(&ip, &bc, "a controller state in the plant");
    // Re-sealed garbage: right magic, version, length and CRC.
    let mut forged = bp[..16].to_vec();
    let n = u32::from_le_bytes(bp[12..16].try_into().unwrap()) as usize;
    forged.extend(std::iter::repeat_n(0xA5u8, n));
    let crc = crc32(&forged);
    forged.extend(crc.to_le_bytes());
    assert_rejected(&ip, &forged, "a re-sealed garbage payload");
    // A well-formed state whose GUID was changed (and the CRC fixed up): the GUID check alone
    // must refuse it.
    for (i, good) in [(&ip, &bp), (&ic, &bc)] {
        let mut b = good.to_vec();
        let g = 17 + 1; // first GUID character after '{' (postcard: length byte at 16)
        assert_eq!(b[17], b'{');
        b[g] = if b[g] == b'0' { b'1' } else { b'0' };
        let n = b.len() - 4;
        let crc = crc32(&b[..n]);
        b[n..].copy_from_slice(&crc.to_le_bytes());
        assert_rejected(i, &b, "a state with another GUID");
        assert!(i.logs().iter().any(|e| e.message.contains("GUID")), "{:?}", i.logs());
    }
    // A state pointer of the other FMU is refused by fmi2SetFMUstate (not dereferenced).
    let mut sc = ic.new_state();
    let k = ip.log_len();
    assert_eq!(ip.set_state(sc), ERROR);
    ip.assert_logged_since(k, ERROR, "fmi2SetFMUstate");
    assert_eq!(ic.free_state(&mut sc), OK);
}

/// CRC-32 (IEEE), as the format uses (bitwise; test-only).
fn crc32(data: &[u8]) -> u32 {
    let mut crc = 0xFFFF_FFFFu32;
    for &b in data {
        crc ^= b as u32;
        for _ in 0..8 {
            crc = if crc & 1 != 0 { (crc >> 1) ^ 0xEDB8_8320 } else { crc >> 1 };
        }
    }
    !crc
}

/// The documented format (docs/state-format.md): magic, version 8, payload length, CRC-32 of
/// everything before it.
#[test]
fn serialized_format_matches_docs() {
    for fmu in every_model() {
        let i = fmu.instance(&format!("{}-format", fmu.model));
        let b = serialized(&i);
        assert_eq!(&b[..8], b"SHSMCFMU");
        assert_eq!(u32::from_le_bytes(b[8..12].try_into().unwrap()), 8);
        let n = u32::from_le_bytes(b[12..16].try_into().unwrap()) as usize;
        assert_eq!(b.len(), 16 + n + 4);
        assert_eq!(u32::from_le_bytes(b[16 + n..].try_into().unwrap()), crc32(&b[..16 + n]));
        // The GUID is the first field of the payload (postcard: varint length, bytes).
        let g = fmu.guid.as_bytes();
        assert_eq!(b[16] as usize, g.len());
        assert_eq!(&b[17..17 + g.len()], g);
        // Then the snapshot, whose first field is the interface (variant 0: Co-Simulation).
        assert_eq!(b[17 + g.len()], 0);
        // A buffer too small for the state is refused, with the needed size logged.
        let mut s = i.new_state();
        let mut small = vec![0u8; b.len() - 1];
        let k = i.log_len();
        assert_eq!(i.serialize_into(s, &mut small), ERROR);
        i.assert_logged_since(k, ERROR, "fmi2SerializeFMUstate");
        // A larger buffer is fine (the state fills its start).
        let mut big = vec![0xEEu8; b.len() + 10];
        assert_eq!(i.serialize_into(s, &mut big), OK);
        assert_eq!(&big[..b.len()], &b[..]);
        assert_eq!(i.free_state(&mut s), OK);
    }
}

/// A buffer of another format version (here: 1 and 2, written by builds with another law 2 memory)
/// is refused even when its CRC is right, and the log names both versions; its payload is not
/// guessed at.
#[test]
fn states_of_another_format_version_are_rejected() {
    for fmu in every_model() {
        let i = fmu.instance(&format!("{}-version", fmu.model));
        i.init();
        let good = serialized(&i);
        // every earlier format, the next one and garbage
        for version in (1..FORMAT_VERSION).chain([FORMAT_VERSION + 1, u32::MAX]) {
            let mut b = good.clone();
            b[8..12].copy_from_slice(&version.to_le_bytes());
            let n = b.len() - 4;
            let crc = crc32(&b[..n]);
            b[n..].copy_from_slice(&crc.to_le_bytes());
            let k = i.log_len();
            assert_rejected(&i, &b, &format!("format version {version}"));
            let logs = i.logs();
            assert!(
                logs[k..].iter().any(|e| e.message.contains(&format!("format {version}")) && e.message.contains(&format!("reads {FORMAT_VERSION}"))),
                "{:?}",
                &logs[k..]
            );
        }
        // The unmodified buffer still restores.
        let mut s = null_mut();
        assert_eq!(i.deserialize(&good, &mut s), OK, "{:?}", i.logs());
        assert!(!s.is_null());
        assert_eq!(i.free_state(&mut s), OK);
    }
}

#[test]
fn freeing_a_state_twice_is_refused() {
    for fmu in every_model() {
        let i = fmu.instance(&format!("{}-double-free", fmu.model));
        let mut s = i.new_state();
        let mut copy = s;
        assert_eq!(i.free_state(&mut s), OK);
        assert!(s.is_null());
        // Freeing NULL is a no-op (FMI 2.0); the stale copy is refused.
        assert_eq!(i.free_state(&mut s), OK);
        let n = i.log_len();
        assert_eq!(i.free_state(&mut copy), ERROR, "{}: a freed state was freed again", fmu.model);
        i.assert_logged_since(n, ERROR, "fmi2FreeFMUstate");
        // ... and so are setting and serializing it.
        assert_eq!(i.set_state(copy), ERROR);
        assert_eq!(i.state_size(copy).0, ERROR);
        let mut buf = [0u8; 4096];
        assert_eq!(i.serialize_into(copy, &mut buf), ERROR);
    }
}

#[test]
fn states_of_another_instance_are_refused() {
    for fmu in every_model() {
        let a = fmu.instance(&format!("{}-owner", fmu.model));
        let b = fmu.instance(&format!("{}-thief", fmu.model));
        a.init();
        b.init();
        let mut sa = a.new_state();
        let n = b.log_len();
        assert_eq!(b.set_state(sa), ERROR, "{}: state of another instance accepted", fmu.model);
        b.assert_logged_since(n, ERROR, "fmi2SetFMUstate");
        let mut slot = sa;
        assert_eq!(b.free_state(&mut slot), ERROR);
        assert_eq!(slot, sa, "a refused free leaves the pointer");
        let mut slot = sa;
        assert_eq!(b.get_state(&mut slot), ERROR, "overwriting another instance's state");
        assert_eq!(b.state_size(sa).0, ERROR);
        let bytes = a.serialize(sa);
        let mut slot = sa;
        assert_eq!(b.deserialize(&bytes, &mut slot), ERROR, "deserializing into another instance's state");
        // The owner still has it, intact.
        assert_eq!(a.set_state(sa), OK);
        assert_eq!(a.do_step(0.0, H), OK);
        // Its bytes, though, are portable: another instance may deserialize them as its own.
        let reset = b.reset();
        assert_eq!(reset, OK);
        let mut sb = null_mut();
        assert_eq!(b.deserialize(&bytes, &mut sb), OK);
        assert_eq!(b.set_state(sb), OK);
        assert_eq!(b.do_step(0.0, H), OK);
        assert_eq!(bits_of(&a.reals(&fmu.real_outputs())), bits_of(&b.reals(&fmu.real_outputs())));
        assert_eq!(b.free_state(&mut sb), OK);
        assert_eq!(a.free_state(&mut sa), OK);
        // A state never handed out (a bogus pointer) is refused without being dereferenced.
        let mut bogus = 0x10 as *mut std::ffi::c_void;
        assert_eq!(a.set_state(bogus), ERROR);
        assert_eq!(a.free_state(&mut bogus), ERROR);
        let mut s = null_mut();
        assert_eq!(a.set_state(s), ERROR, "NULL state");
        assert_eq!(a.free_state(&mut s), OK, "freeing NULL");
    }
}

/// States left unfreed are released with the instance (checked for leaks by the resource tests
/// and valgrind); freeing the instance with live states must not crash.
#[test]
fn states_left_at_free_instance_are_released() {
    for fmu in every_model() {
        let i = fmu.instance(&format!("{}-leftover", fmu.model));
        i.init();
        for _ in 0..5 {
            let _ = i.new_state();
        }
        let b = serialized(&i);
        let mut s = null_mut();
        assert_eq!(i.deserialize(&b, &mut s), OK);
        drop(i);
    }
}

#[test]
fn a_restored_state_brings_back_its_parameters_into_the_law() {
    // The controller derives its law parameters once per parameter change (a cache beside the
    // variables): restoring an FMU state taken before a tunable change must bring the law back
    // to the old parameters, for the paper's law and for law 2.
    let c = controller();
    // (law 2's tau1 ramps from 0 (L26), so its first step shows c_orient in ORIENT's surface s1)
    for (law, tunable, output) in [(0, "c1", "s1"), (2, "law2_k_reach", "tau2"), (2, "law2_c_orient", "s1")] {
        let i = c.instance(&format!("restore-params-{law}-{tunable}"));
        assert_eq!(i.set_integer(&[c.vr("law")], &[law]), OK);
        i.init();
        // A measurement off the reference, so the law acts.
        assert_eq!(i.set_real(&[c.vr("phi"), c.vr("q"), c.vr("r")], &[0.3, 0.4, -0.2]), OK);
        let before = i.real(c.vr(output));
        let mut s = i.new_state();
        let x = c.var(tunable).start.unwrap();
        assert_eq!(i.set_real(&[c.vr(tunable)], &[0.25 * x]), OK, "{:?}", i.logs());
        let changed = i.real(c.vr(output));
        assert_ne!(changed.to_bits(), before.to_bits(), "law {law}: {tunable} had no effect on {output}");
        assert_eq!(i.set_state(s), OK);
        assert_eq!(i.real(c.vr(tunable)), x);
        assert_eq!(i.real(c.vr(output)).to_bits(), before.to_bits(), "law {law}: {output} after restoring {tunable}");
        assert_eq!(i.free_state(&mut s), OK);
    }
}

/// Law 2's disturbance identifier (src/identifier.rs) keeps a window of samples that grows to 4 s
/// (at most 31 blocks of one dither period, 32 bytes each; blocks of the approach's large torques
/// are left out): a state taken after its first fits carries the window (the buffer is at least
/// ten samples longer than at the start), restores in a fresh instance and continues
/// bit-identically through further fits.
#[test]
fn law2_identifier_window_round_trips() {
    let law2 = |_: &Instance, c: &Instance| {
        assert_eq!(c.set_integer(&[controller().vr("law")], &[2]), OK);
    };
    let mut l = Loop::with("identifier", law2);
    let _ = l.run(10, H);
    let early = serialized(&l.ctrl).len();
    let _ = l.run(5990, H); // 6 s: the identifier has fitted, once per 0.2 s
    let t = l.t;
    let (bp, bc) = (serialized(&l.plant), serialized(&l.ctrl));
    assert!(bc.len() > early + 10 * 32, "the window is in the state: {} bytes, {early} at the start", bc.len());
    let first = l.run(600, H); // three more fits
    let mut l2 = Loop::with("identifier-2", law2);
    let (mut sp, mut sc) = l2.restore(&bp, &bc, t);
    assert_eq!(l2.run(600, H), first);
    assert_eq!(l2.plant.free_state(&mut sp), OK);
    assert_eq!(l2.ctrl.free_state(&mut sc), OK);
}

/// Issue 37: a serialized state is untrusted input. Mutants of real states (law 2 in a closed
/// loop, the plant, the arc experiment's models) whose payload is altered and re-framed with a
/// valid CRC, so that only the checks behind the frame stand between them and the model: each is
/// refused by fmi2DeSerializeFMUstate (naming the field), or it restores and then runs 20 steps
/// without a panic (the layer's catch would log "a panic was caught"; its message would reach the
/// master's stderr). Half the mutants write a hostile number (NaN, inf, +-1.3e163, -1, 0) over
/// eight bytes at a random place, where postcard keeps a f64 as it is; the others flip bytes.
/// ABI_FUZZ_CASES mutants per state (default 2000).
#[test]
fn reframed_mutants_are_refused_or_run_cleanly() {
    let cases = std::env::var("ABI_FUZZ_CASES").ok().and_then(|s| s.parse().ok()).unwrap_or(2000u64);
    let mut l = Loop::with("mutants", |_, c| assert_eq!(c.set_integer(&[c.fmu.vr("law")], &[2]), OK));
    let _ = l.run(400, H);
    let mut sources = vec![(plant(), serialized(&l.plant)), (controller(), serialized(&l.ctrl))];
    for fmu in every_model().into_iter().skip(2) {
        let i = fmu.instance(&format!("{}-mutant-source", fmu.model));
        i.init();
        for k in 0..50 {
            assert_eq!(i.do_step(k as f64 * H, H), OK);
        }
        sources.push((fmu, serialized(&i)));
    }
    let hostile: [f64; 7] = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1.3e163, -1.3e163, -1.0, 0.0];
    let mut rng = Rng::new(37);
    for (fmu, bytes) in sources {
        let n = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
        let (mut refused, mut ran) = (0, 0);
        for case in 0..cases {
            let mut b = bytes.clone();
            if rng.chance(50) {
                let at = 16 + rng.below((n - 8) as u64) as usize;
                b[at..at + 8].copy_from_slice(&rng.pick(&hostile).to_le_bytes());
            } else {
                for _ in 0..1 + rng.below(3) {
                    let at = 16 + rng.below(n as u64) as usize;
                    b[at] ^= 1 << rng.below(8);
                }
            }
            let crc = crc32(&b[..16 + n]);
            b[16 + n..].copy_from_slice(&crc.to_le_bytes());
            let i = fmu.instance(&format!("{}-mutant-{case}", fmu.model));
            i.init();
            let mut s = null_mut();
            if i.deserialize(&b, &mut s) != OK {
                refused += 1;
                assert!(i.logs().iter().any(|e| e.status == ERROR && e.message.contains("fmi2DeSerializeFMUstate")), "{:?}", i.logs());
                continue;
            }
            ran += 1;
            if i.set_state(s) == OK {
                let inputs: Vec<u32> = fmu.vars_where(|v| v.ty == Ty::Real && v.is("input")).iter().map(|v| v.vr).collect();
                for _ in 0..20 {
                    let (st, t) = i.get_real_status(LAST_SUCCESSFUL_TIME);
                    if st != OK {
                        break;
                    }
                    let _ = i.set_real(&inputs, &vec![0.1; inputs.len()]);
                    if i.do_step(t, H) != OK {
                        break;
                    }
                    let _ = i.get_real(&fmu.real_outputs());
                }
            }
            let _ = i.free_state(&mut s);
            let panics: Vec<_> = i.logs().into_iter().filter(|e| e.message.contains("panic")).collect();
            assert!(panics.is_empty(), "{}: mutant {case} reached a panic: {panics:?}", fmu.model);
        }
        eprintln!("{}: {refused} mutants refused, {ran} restored and ran, no panic", fmu.model);
        assert!(ran > 0 && refused > 0, "{}: the mutants must exercise both paths ({refused} refused, {ran} ran)", fmu.model);
    }
}
