# dualposed, the service: configuration, transports, body registry, status.
# (see service/README section in the top-level README)
