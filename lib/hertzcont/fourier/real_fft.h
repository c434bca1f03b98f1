#pragma once
/// A forward/backward real FFT pair of one size with its own buffers (FFTW plans made once at
/// construction; Forward()/Backward() only execute them). Unnormalised, FFTW's conventions:
///   spectrum[m] = sum_j real[j] e^{-2 pi i j m / n},  m = 0..n/2,
///   Backward: real[j] = sum_{m=0}^{n-1} spectrum[m] e^{+2 pi i j m / n} (Hermitian extension).
#include <complex>
#include <memory>
#include <span>

namespace hertzcont {

class RealFft {
 public:
  explicit RealFft(int n);  ///< n >= 2
  ~RealFft();
  RealFft(RealFft&&) noexcept;
  RealFft& operator=(RealFft&&) noexcept;
  RealFft(const RealFft&) = delete;
  RealFft& operator=(const RealFft&) = delete;

  int size() const;
  std::span<double> real();                 ///< n samples
  std::span<std::complex<double>> spectrum();  ///< n/2 + 1 bins
  void Forward();   ///< real -> spectrum
  void Backward();  ///< spectrum -> real (the spectrum is overwritten)

 private:
  struct Plans;
  std::unique_ptr<Plans> plans_;
};

}  // namespace hertzcont
