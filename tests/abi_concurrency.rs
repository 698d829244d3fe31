//! Threads and resources, through the C ABI of both FMUs: instances on eight threads give the
//! results of a serial run bit for bit, and thousands of instance and FMU-state cycles do not
//! grow the resident memory.

mod common;
use common::*;
use std::ptr::null_mut;
use std::sync::{Barrier, Mutex, MutexGuard};

/// The tests of this binary run one at a time: the memory tests read the process's RSS, which
/// another test's threads would disturb.
static SERIAL: Mutex<()> = Mutex::new(());

fn serial() -> MutexGuard<'static, ()> {
    SERIAL.lock().unwrap_or_else(|e| e.into_inner())
}

const H: f64 = 1e-3;
const THREADS: usize = 8;
const STEPS: usize = 300;

/// Job `k`: a closed loop with its own references and one FMU-state rewind in the middle; the
/// output bits of every step.
fn job(k: usize, barrier: Option<&Barrier>) -> Vec<Vec<u64>> {
    let mut l = Loop::with(&format!("job{k}"), |_, c| {
        let refs = [c.fmu.vr("phi_ref"), c.fmu.vr("theta_ref"), c.fmu.vr("psi_ref")];
        let x = k as f64 * 0.01;
        assert_eq!(c.set_real(&refs, &[0.5 + x, 1.0 - x, 1.5 + x]), OK);
    });
    if let Some(b) = barrier {
        b.wait(); // all threads step at once
    }
    let mut out = l.run(STEPS / 2, H);
    let (mut sp, mut sc) = (l.plant.new_state(), l.ctrl.new_state());
    let t = l.t;
    let ahead = l.run(10, H);
    assert_eq!(l.plant.set_state(sp), OK);
    assert_eq!(l.ctrl.set_state(sc), OK);
    l.t = t;
    let again = l.run(10, H);
    assert_eq!(ahead, again, "job {k}: rewind differs");
    out.extend(again);
    out.extend(l.run(STEPS / 2 - 10, H));
    assert_eq!(l.plant.free_state(&mut sp), OK);
    assert_eq!(l.ctrl.free_state(&mut sc), OK);
    // The logs stayed with their instances.
    assert!(l.plant.logs().iter().all(|e| e.instance == format!("job{k}-plant")));
    assert!(l.ctrl.logs().iter().all(|e| e.instance == format!("job{k}-ctrl")));
    out
}

#[test]
fn eight_threads_match_a_serial_run() {
    let _g = serial();
    let serial_run: Vec<_> = (0..THREADS).map(|k| job(k, None)).collect();
    // The jobs differ from each other, so a mix-up between threads would show.
    for k in 1..THREADS {
        assert_ne!(serial_run[0].last(), serial_run[k].last(), "jobs 0 and {k} coincide");
    }
    for round in 0..2 {
        let barrier = Barrier::new(THREADS);
        let parallel: Vec<_> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..THREADS).map(|k| {
                let b = &barrier;
                s.spawn(move || job(k, Some(b)))
            }).collect();
            handles.into_iter().map(|h| h.join().expect("thread panicked")).collect()
        });
        for k in 0..THREADS {
            assert_eq!(parallel[k], serial_run[k], "round {round}: thread {k} differs from the serial run");
        }
    }
}

/// Several instances of each FMU stepped in turn in one thread do not affect each other.
#[test]
fn interleaved_instances_are_independent() {
    let _g = serial();
    let alone: Vec<_> = (0..3).map(|k| job(k, None)).collect();
    let mut loops: Vec<Loop> = (0..3)
        .map(|k| {
            Loop::with(&format!("job{k}"), |_, c| {
                let refs = [c.fmu.vr("phi_ref"), c.fmu.vr("theta_ref"), c.fmu.vr("psi_ref")];
                let x = k as f64 * 0.01;
                assert_eq!(c.set_real(&refs, &[0.5 + x, 1.0 - x, 1.5 + x]), OK);
            })
        })
        .collect();
    let mut got = vec![Vec::new(); 3];
    for _ in 0..STEPS / 2 {
        for (k, l) in loops.iter_mut().enumerate() {
            got[k].push(l.step(H));
        }
    }
    for k in 0..3 {
        assert_eq!(got[k][..], alone[k][..STEPS / 2], "instance {k} disturbed by its neighbours");
    }
}

/// An instance created on one thread may be used and freed on another (one thread at a time).
#[test]
fn instances_move_between_threads() {
    let _g = serial();
    let expected = job(3, None);
    let l = std::thread::spawn(|| {
        let mut l = Loop::with("job3", |_, c| {
            let refs = [c.fmu.vr("phi_ref"), c.fmu.vr("theta_ref"), c.fmu.vr("psi_ref")];
            assert_eq!(c.set_real(&refs, &[0.53, 0.97, 1.53]), OK);
        });
        let first = l.run(STEPS / 2, H);
        (l, first)
    })
    .join()
    .unwrap();
    let (mut l, first) = l;
    assert_eq!(first[..], expected[..STEPS / 2]);
    let next = std::thread::spawn(move || {
        let n = l.run(5, H);
        drop(l);
        n
    })
    .join()
    .unwrap();
    assert_eq!(next.len(), 5);
}

fn rss_growth_kib(warmup: usize, cycles: usize, mut f: impl FnMut(usize)) -> (u64, u64, i64) {
    for k in 0..warmup {
        f(k);
    }
    let before = rss_kib();
    for k in 0..cycles {
        f(warmup + k);
    }
    let after = rss_kib();
    (before, after, after as i64 - before as i64)
}

/// Fixed slack for allocator noise, not proportional to the number of cycles.
const SLACK_KIB: i64 = 2 * 1024;

#[test]
fn instance_cycles_do_not_grow_memory() {
    let _g = serial();
    let (p, c) = (plant(), controller());
    let cycle = |k: usize| {
        for fmu in [p, c] {
            let i = Instance::new(fmu, &format!("cycle-{}", k % 7), k.is_multiple_of(2));
            let input = fmu.first_input();
            assert_eq!(i.set_real(&[input.vr], &[input.good_value()]), OK);
            i.init();
            for s in 0..3 {
                assert_eq!(i.do_step(s as f64 * H, H), OK);
            }
            let _ = i.reals(&fmu.real_outputs());
            if k.is_multiple_of(5) {
                assert_eq!(i.do_step(0.0, H), ERROR); // an error path too
            }
            let _ = i.new_state(); // left for fmi2FreeInstance to release
        }
    };
    let (before, after, growth) = rss_growth_kib(300, 3000, cycle);
    eprintln!("VmRSS {before} KiB -> {after} KiB over 3000 instance cycles");
    assert!(growth <= SLACK_KIB, "VmRSS grew by {growth} KiB over 3000 instance cycles ({before} -> {after})");
}

#[test]
fn fmu_state_cycles_do_not_grow_memory() {
    let _g = serial();
    let mut l = Loop::new("state-cycles");
    let _ = l.run(20, H);
    let mut t = l.t;
    let cycle = |_k: usize| {
        for i in [&l.plant, &l.ctrl] {
            let mut s = i.new_state();
            let bytes = i.serialize(s);
            let mut d = null_mut();
            assert_eq!(i.deserialize(&bytes, &mut d), OK);
            assert_eq!(i.set_state(d), OK);
            assert_eq!(i.get_state(&mut s), OK); // overwrite in place
            let mut bad = bytes.clone();
            bad[20] ^= 0x40;
            let mut e = null_mut();
            assert_eq!(i.deserialize(&bad, &mut e), ERROR);
            assert!(e.is_null());
            assert_eq!(i.set_state(d), OK); // leaves the error state
            assert_eq!(i.free_state(&mut d), OK);
            assert_eq!(i.free_state(&mut s), OK);
            i.clear_logs();
        }
        assert_eq!(l.plant.do_step(t, H), OK);
        assert_eq!(l.ctrl.do_step(t, H), OK);
        t += H;
    };
    let (before, after, growth) = rss_growth_kib(500, 5000, cycle);
    eprintln!("VmRSS {before} KiB -> {after} KiB over 5000 FMU-state cycles");
    assert!(
        growth <= SLACK_KIB,
        "VmRSS grew by {} KiB over 5000 FMU-state cycles ({before} -> {after})",
        growth
    );
}
