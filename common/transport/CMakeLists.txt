# transport: how bytes move between the learner and the actors (DESIGN.md §8): the Transport
# interface, the in-process transport for deterministic tests, Cyclone DDS, and the run id and
# domain that address a run. Knows nothing of the payloads. May use: util.
mndq_cc_library(NAME mndq_transport
  SRCS dds_transport.cc inproc_transport.cc run_address.cc
  DEPS mndq_util mndq_envelope_idl CycloneDDS::ddsc absl::status absl::statusor absl::strings
       absl::time)
