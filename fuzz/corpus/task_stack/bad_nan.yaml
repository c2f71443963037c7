robot: lbr4
stiffness: .nan
tasks: []
