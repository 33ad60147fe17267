#pragma once
// The CRF part of the Python module `pgm` (crf_bindings.cpp).

#include <pybind11/pybind11.h>

/// Adds Dataset, CrfModel, Prediction, the cross-validation results,
/// read_dataset, parse_dataset, load_model, train and crossval to `m`.
void add_crf_bindings(pybind11::module_& m);
