/** Typed loads and stores at byte addresses of the kernel's memory, indexed by element. */
@inline
export function i32At(base: usize, index: i32): i32 {
  return load<i32>(base + (<usize>index << 2));
}

@inline
export function f64At(base: usize, index: i32): f64 {
  return load<f64>(base + (<usize>index << 3));
}

@inline
export function setF64(base: usize, index: i32, v: f64): void {
  store<f64>(base + (<usize>index << 3), v);
}

@inline
export function stateAt(base: usize, t: i32): i32 {
  return <i32>load<i16>(base + (<usize>t << 1));
}
