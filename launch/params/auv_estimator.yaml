# DR, EKF and PF of auv1 on the sensor topics; models, prior and filters from its estimators file.
estimators: launch/params/auv1_estimators.yaml
vehicle: auv1
