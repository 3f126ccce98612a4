#include "util/surfaces.h"

#include <cmath>
#include <random>

namespace hftest {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Portable uniform in [-0.5, 0.5): std::uniform_real_distribution is implementation-defined.
double Jitter(std::mt19937 &rng) { return (static_cast<double>(rng() >> 8) / 16777216.0) - 0.5; }

double Gaussian(std::mt19937 &rng) {
  const double u1 = (static_cast<double>(rng() >> 8) + 0.5) / 16777216.0;
  const double u2 = (static_cast<double>(rng() >> 8) + 0.5) / 16777216.0;
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * kPi * u2);
}

}  // namespace

SampledSurface SampleSphere(double radius, double spacing, const hf::Vec3 &centre) {
  SampledSurface s;
  const double area = 4.0 * kPi * radius * radius;
  const int n = std::max(4, static_cast<int>(std::lround(area / (spacing * spacing))));
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden * i;
    const hf::Vec3 nrm(r * std::cos(phi), r * std::sin(phi), z);
    s.normals.push_back(nrm);
    s.points.push_back(centre + radius * nrm);
  }
  return s;
}

SampledSurface SampleTorus(double major_radius, double minor_radius, double spacing) {
  SampledSurface s;
  const int nu = std::max(3, static_cast<int>(std::lround(2 * kPi * major_radius / spacing)));
  const int nv = std::max(3, static_cast<int>(std::lround(2 * kPi * minor_radius / spacing)));
  for (int i = 0; i < nu; ++i) {
    const double u = 2 * kPi * i / nu;
    for (int j = 0; j < nv; ++j) {
      const double v = 2 * kPi * (j + 0.5 * (i % 2)) / nv;
      const hf::Vec3 ring(std::cos(u), std::sin(u), 0.0);
      const hf::Vec3 nrm = std::cos(v) * ring + std::sin(v) * hf::Vec3(0, 0, 1);
      s.normals.push_back(nrm);
      s.points.push_back(major_radius * ring + minor_radius * nrm);
    }
  }
  return s;
}

SampledSurface SamplePlane(double size, double spacing, double noise, uint32_t seed) {
  SampledSurface s;
  std::mt19937 rng(seed);
  const int n = std::max(1, static_cast<int>(std::lround(size / spacing)));
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double x = (i + 0.5 + 0.5 * Jitter(rng)) * spacing;
      const double y = (j + 0.5 + 0.5 * Jitter(rng)) * spacing;
      s.points.emplace_back(x, y, noise * Gaussian(rng));
      s.normals.emplace_back(0, 0, 1);
    }
  }
  return s;
}

SampledSurface SampleTerrain(double size, double spacing, double amplitude, double frequency,
                             uint32_t seed) {
  SampledSurface s;
  std::mt19937 rng(seed);
  const int n = std::max(1, static_cast<int>(std::lround(size / spacing)));
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double x = (i + 0.5 + 0.5 * Jitter(rng)) * spacing;
      const double y = (j + 0.5 + 0.5 * Jitter(rng)) * spacing;
      const double z = amplitude * std::sin(x * frequency) * std::cos(y * frequency);
      const double dzdx = amplitude * frequency * std::cos(x * frequency) * std::cos(y * frequency);
      const double dzdy = -amplitude * frequency * std::sin(x * frequency) * std::sin(y * frequency);
      s.points.emplace_back(x, y, z);
      s.normals.push_back(hf::Vec3(-dzdx, -dzdy, 1.0).normalized());
    }
  }
  return s;
}

SampledSurface SampleBox(const hf::Vec3 &lo, const hf::Vec3 &hi, double spacing, uint32_t seed) {
  SampledSurface s;
  std::mt19937 rng(seed);
  for (int axis = 0; axis < 3; ++axis) {
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    const int na = std::max(1, static_cast<int>(std::lround((hi[a] - lo[a]) / spacing)));
    const int nb = std::max(1, static_cast<int>(std::lround((hi[b] - lo[b]) / spacing)));
    for (int side = 0; side < 2; ++side) {
      for (int i = 0; i < na; ++i) {
        for (int j = 0; j < nb; ++j) {
          hf::Vec3 p;
          p[axis] = side ? hi[axis] : lo[axis];
          p[a] = lo[a] + (i + 0.5 + 0.5 * Jitter(rng)) * (hi[a] - lo[a]) / na;
          p[b] = lo[b] + (j + 0.5 + 0.5 * Jitter(rng)) * (hi[b] - lo[b]) / nb;
          hf::Vec3 nrm = hf::Vec3::Zero();
          nrm[axis] = side ? 1.0 : -1.0;
          s.points.push_back(p);
          s.normals.push_back(nrm);
        }
      }
    }
  }
  return s;
}

hf::TriangleMesh GridMesh(int n, double spacing, const std::function<double(int, int)> &height) {
  hf::TriangleMesh m;
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < n; ++i) m.vertices.emplace_back(spacing * i, spacing * j, height(i, j));
  }
  for (uint32_t j = 0; j + 1 < uint32_t(n); ++j) {
    for (uint32_t i = 0; i + 1 < uint32_t(n); ++i) {
      const uint32_t a = j * n + i, b = a + 1, c = a + n, d = c + 1;
      m.faces.push_back({a, b, d});
      m.faces.push_back({a, d, c});
    }
  }
  return m;
}

}  // namespace hftest
