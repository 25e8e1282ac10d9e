"""UMI RTX arm: serial protocol, pyserial driver, kinematics and the controller emulator."""
