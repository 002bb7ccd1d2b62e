# SPDX-License-Identifier: MIT
"""The paper's networks (Velas et al. 2018, Sec. III-B/C); torch stays inside this package.

Public wrappers take and return numpy: see `cnnslam.nn.models`.
"""
