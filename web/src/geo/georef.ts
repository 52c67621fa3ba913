// WGS84 ↔ model frame through the package's georeference (docs/FORMAT.md): model +X is
// east and −Z north when heading_deg = 0; heading_deg is the azimuth of −Z.
//
// Exact: geodetic → ECEF → east/north/up at the origin (and back, with Bowring's
// latitude iteration), so the result does not drift with the distance from the origin
// (the equirectangular shortcut is off by ~4 cm at 1 km).

import type { Georeference, Vec3 } from '../engine/manifest';

const A = 6378137.0; // WGS84 semi-major axis, m
const F = 1 / 298.257223563;
const E2 = F * (2 - F);
const B = A * (1 - F);
const DEG = Math.PI / 180;

function ecef(latDeg: number, lonDeg: number, h: number, out: Vec3): Vec3 {
  const p = latDeg * DEG;
  const l = lonDeg * DEG;
  const s = Math.sin(p);
  const n = A / Math.sqrt(1 - E2 * s * s);
  out[0] = (n + h) * Math.cos(p) * Math.cos(l);
  out[1] = (n + h) * Math.cos(p) * Math.sin(l);
  out[2] = (n * (1 - E2) + h) * s;
  return out;
}

const o: Vec3 = [0, 0, 0];
const q: Vec3 = [0, 0, 0];

/**
 * Writes the model-frame point of (lat, lon, alt) into `out`; with `altM` null the
 * point is taken at the origin's altitude and y is the origin's.
 */
export function wgs84ToModel(
  geo: Georeference,
  latDeg: number,
  lonDeg: number,
  altM: number | null,
  out: Vec3,
): Vec3 {
  ecef(geo.latitude_deg, geo.longitude_deg, geo.altitude_m, o);
  ecef(latDeg, lonDeg, altM ?? geo.altitude_m, q);
  const dx = q[0] - o[0];
  const dy = q[1] - o[1];
  const dz = q[2] - o[2];
  const p = geo.latitude_deg * DEG;
  const l = geo.longitude_deg * DEG;
  const sp = Math.sin(p);
  const cp = Math.cos(p);
  const sl = Math.sin(l);
  const cl = Math.cos(l);
  const e = -sl * dx + cl * dy;
  const n = -sp * cl * dx - sp * sl * dy + cp * dz;
  const u = cp * cl * dx + cp * sl * dy + sp * dz;
  const t = geo.heading_deg * DEG;
  const c = Math.cos(t);
  const s = Math.sin(t);
  out[0] = e * c - n * s + geo.origin_model[0];
  out[1] = (altM === null ? 0 : u) + geo.origin_model[1];
  out[2] = -(e * s + n * c) + geo.origin_model[2];
  return out;
}

/** The inverse of {@link wgs84ToModel}: [lat°, lon°, ellipsoidal height m] of a model point. */
export function modelToWgs84(geo: Georeference, point: Vec3): Vec3 {
  const x = point[0] - geo.origin_model[0];
  const up = point[1] - geo.origin_model[1];
  const z = point[2] - geo.origin_model[2];
  const t = geo.heading_deg * DEG;
  const c = Math.cos(t);
  const s = Math.sin(t);
  // x = e c − n s, −z = e s + n c  ⇒  e = x c − z s, n = −x s − z c.
  const e = x * c - z * s;
  const n = -x * s - z * c;
  const p = geo.latitude_deg * DEG;
  const l = geo.longitude_deg * DEG;
  const sp = Math.sin(p);
  const cp = Math.cos(p);
  const sl = Math.sin(l);
  const cl = Math.cos(l);
  ecef(geo.latitude_deg, geo.longitude_deg, geo.altitude_m, o);
  const X = o[0] - sl * e - sp * cl * n + cp * cl * up;
  const Y = o[1] + cl * e - sp * sl * n + cp * sl * up;
  const Z = o[2] + cp * n + sp * up;
  const r = Math.hypot(X, Y);
  let lat = Math.atan2(Z, r * (1 - E2));
  for (let i = 0; i < 5; i++) {
    const sl2 = Math.sin(lat);
    const nn = A / Math.sqrt(1 - E2 * sl2 * sl2);
    lat = Math.atan2(Z + E2 * nn * sl2, r);
  }
  const sl3 = Math.sin(lat);
  const nn = A / Math.sqrt(1 - E2 * sl3 * sl3);
  const h = Math.abs(Math.cos(lat)) > 1e-9 ? r / Math.cos(lat) - nn : Math.abs(Z) - B;
  return [lat / DEG, Math.atan2(Y, X) / DEG, h];
}

/** The walker's yaw (degrees clockwise from model −Z) facing compass azimuth `azimuthDeg`. */
export function yawFromAzimuth(geo: Georeference, azimuthDeg: number): number {
  return (((azimuthDeg - geo.heading_deg) % 360) + 360) % 360;
}
