# Λ and Γ of the USAR world for the benchmark instances (shape of a scenario's resources: block).
agent: commander
objects: [mk1, mk2]
influences: ["(at {resource} ?l)"]
in_use: ["(has ?agent {resource})"]
