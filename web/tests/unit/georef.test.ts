import { describe, expect, it } from 'vitest';
import { modelToWgs84, wgs84ToModel, yawFromAzimuth } from '../../src/geo/georef';
import type { Georeference, Vec3 } from '../../src/engine/manifest';

// The exact transform, independently: geodetic → ECEF → ENU at the origin.
const A = 6378137;
const F = 1 / 298.257223563;
const E2 = F * (2 - F);
const rad = (d: number) => (d * Math.PI) / 180;
function ecef(lat: number, lon: number, h: number): Vec3 {
  const p = rad(lat);
  const l = rad(lon);
  const n = A / Math.sqrt(1 - E2 * Math.sin(p) ** 2);
  return [(n + h) * Math.cos(p) * Math.cos(l), (n + h) * Math.cos(p) * Math.sin(l), (n * (1 - E2) + h) * Math.sin(p)];
}
function enu(geo: Georeference, lat: number, lon: number, h: number): Vec3 {
  const o = ecef(geo.latitude_deg, geo.longitude_deg, geo.altitude_m);
  const q = ecef(lat, lon, h);
  const d = [q[0] - o[0], q[1] - o[1], q[2] - o[2]];
  const p = rad(geo.latitude_deg);
  const l = rad(geo.longitude_deg);
  return [
    -Math.sin(l) * d[0]! + Math.cos(l) * d[1]!,
    -Math.sin(p) * Math.cos(l) * d[0]! - Math.sin(p) * Math.sin(l) * d[1]! + Math.cos(p) * d[2]!,
    Math.cos(p) * Math.cos(l) * d[0]! + Math.cos(p) * Math.sin(l) * d[1]! + Math.sin(p) * d[2]!,
  ];
}

const wuhan: Georeference = { latitude_deg: 30.5119, longitude_deg: 114.4136, altitude_m: 25, heading_deg: 0, origin_model: [0, 0, 0] };

describe('georeference', () => {
  it('maps north to −Z and east to +X with heading 0', () => {
    const out: Vec3 = [0, 0, 0];
    wgs84ToModel(wuhan, 30.5129, 114.4136, null, out);
    expect(out[0]).toBeCloseTo(0, 6);
    expect(out[2]).toBeCloseTo(-110.86, 1); // 0.001° of latitude at 30.5° ≈ 110.86 m
    wgs84ToModel(wuhan, 30.5119, 114.4146, null, out);
    expect(out[0]).toBeCloseTo(96.0, 0);
    expect(out[2]).toBeCloseTo(0, 2);
  });

  it('agrees with exact ECEF→ENU within 2 cm over 2 km, at any heading and origin', () => {
    for (const heading of [0, 37.5, 90, 211]) {
      const geo: Georeference = { ...wuhan, heading_deg: heading, origin_model: [12, 3, -40] };
      const t = rad(heading);
      for (const [dlat, dlon] of [[0.009, 0.0], [0.0, -0.01], [-0.006, 0.008], [0.0001, 0.0002]]) {
        const lat = wuhan.latitude_deg + dlat!;
        const lon = wuhan.longitude_deg + dlon!;
        const [e, n] = enu(geo, lat, lon, wuhan.altitude_m);
        const expected = [e! * Math.cos(t) - n! * Math.sin(t) + 12, -(e! * Math.sin(t) + n! * Math.cos(t)) - 40];
        const got = wgs84ToModel(geo, lat, lon, null, [0, 0, 0]);
        expect(Math.abs(got[0] - expected[0]!)).toBeLessThan(0.02);
        expect(Math.abs(got[2] - expected[1]!)).toBeLessThan(0.02);
      }
    }
  });

  it('round-trips through the inverse', () => {
    const geo: Georeference = { ...wuhan, heading_deg: 123, origin_model: [5, 1, 7] };
    const p: Vec3 = [-250, 4, 130];
    const [lat, lon, alt] = modelToWgs84(geo, p);
    const back = wgs84ToModel(geo, lat, lon, alt, [0, 0, 0]);
    for (let i = 0; i < 3; i++) expect(back[i]).toBeCloseTo(p[i]!, 6);
  });

  it('crosses the antimeridian', () => {
    const geo: Georeference = { latitude_deg: -16.5, longitude_deg: 179.9995, altitude_m: 0, heading_deg: 0, origin_model: [0, 0, 0] };
    const p = wgs84ToModel(geo, -16.5, -179.9995, null, [0, 0, 0]);
    expect(p[0]).toBeGreaterThan(100);
    expect(p[0]).toBeLessThan(110);
  });

  it('turns a compass azimuth into the model yaw', () => {
    expect(yawFromAzimuth({ ...wuhan, heading_deg: 30 }, 30)).toBe(0);
    expect(yawFromAzimuth({ ...wuhan, heading_deg: 30 }, 0)).toBe(330);
    expect(yawFromAzimuth(wuhan, 90)).toBe(90);
  });
});
