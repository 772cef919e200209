# LCM message definitions; C++ code is generated at build time by lcm-gen (see the poseserver issue).
