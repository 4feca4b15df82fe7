# SPDX-License-Identifier: Apache-2.0
# The client library (tachyctl, tachy-lab, integration tests): TCP with Asio,
# request/response correlation, events, timeouts. Kept apart from the codec,
# which must not see Asio.
tachy_library(protocol_client DEPS tachy::protocol Boost::headers)
