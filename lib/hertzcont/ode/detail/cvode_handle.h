#pragma once
// Internal to ode/: RAII ownership of one CVODE problem (context, state vector, dense matrix
// and linear solver, integrator memory). SUNDIALS return codes are translated here.
#include <cvodes/cvodes.h>  // CVODE with quadratures (the load integrals)
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <stdexcept>
#include <string>

#include "hertzcont/ode/integrator_options.h"

namespace hertzcont::detail {

class CvodeHandle {
 public:
  CvodeHandle(int size, MultistepMethod method) {
    Check(SUNContext_Create(nullptr, &context_), "SUNContext_Create");
    y_ = N_VNew_Serial(size, context_);
    matrix_ = SUNDenseMatrix(size, size, context_);
    solver_ = SUNLinSol_Dense(y_, matrix_, context_);
    memory_ = CVodeCreate(method == MultistepMethod::kAdams ? CV_ADAMS : CV_BDF, context_);
    if (y_ == nullptr || matrix_ == nullptr || solver_ == nullptr || memory_ == nullptr) {
      Release();
      throw std::runtime_error("CVODE: out of memory");
    }
    Check(CVodeSetErrHandlerFn(memory_, &CvodeHandle::Capture, this), "CVodeSetErrHandlerFn");
  }
  ~CvodeHandle() { Release(); }
  CvodeHandle(const CvodeHandle&) = delete;
  CvodeHandle& operator=(const CvodeHandle&) = delete;

  void* memory() const { return memory_; }
  N_Vector y() const { return y_; }
  double* data() const { return N_VGetArrayPointer(y_); }
  SUNMatrix matrix() const { return matrix_; }
  SUNLinearSolver solver() const { return solver_; }
  /// A vector of two for the load's quadratures, made at the first request.
  N_Vector quadrature() {
    if (quadrature_ == nullptr) quadrature_ = N_VNew_Serial(2, context_);
    if (quadrature_ == nullptr) throw std::runtime_error("CVODE: out of memory");
    return quadrature_;
  }
  /// The last message CVODE reported (its error handler is captured, never printed).
  std::string& message() { return message_; }

  /// Throws std::runtime_error for a negative SUNDIALS flag in a set-up call.
  static void Check(int flag, const char* what) {
    if (flag < 0) {
      throw std::runtime_error(std::string("CVODE set-up failed in ") + what + " (flag " +
                               std::to_string(flag) + ")");
    }
  }

 private:
  static void Capture(int /*code*/, const char* module, const char* function, char* msg,
                      void* user_data) {
    static_cast<CvodeHandle*>(user_data)->message_ =
        std::string(module) + "/" + function + ": " + msg;
  }
  void Release() {
    if (memory_ != nullptr) CVodeFree(&memory_);
    if (solver_ != nullptr) SUNLinSolFree(solver_);
    if (matrix_ != nullptr) SUNMatDestroy(matrix_);
    if (y_ != nullptr) N_VDestroy(y_);
    if (quadrature_ != nullptr) N_VDestroy(quadrature_);
    if (context_ != nullptr) SUNContext_Free(&context_);
    memory_ = nullptr;
    solver_ = nullptr;
    matrix_ = nullptr;
    y_ = nullptr;
    quadrature_ = nullptr;
    context_ = nullptr;
  }

  SUNContext context_{nullptr};
  N_Vector y_{nullptr};
  N_Vector quadrature_{nullptr};
  SUNMatrix matrix_{nullptr};
  SUNLinearSolver solver_{nullptr};
  void* memory_{nullptr};
  std::string message_;
};

}  // namespace hertzcont::detail
