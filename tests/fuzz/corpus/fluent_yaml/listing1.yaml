!Fluent
Class_Instance: [Coffee, mug1]
StartTime: [0.0, 0.0]
FinishTime: [0.0, 0.0]
Properties:
  - [hasPose, Pose, poseMug1_0]
  - [hasBBox, BBox, bBoxMug1_0]
---
!Fluent
Class_Instance: [Pose, poseMug1_0]
StartTime: [0.0, 0.0]
FinishTime: [0.0, 0.0]
Properties:
  - [hasX, xsd:float, 5.59]
  - [hasY, xsd:float, 10.30]
  - [hasZ, xsd:float, 0.71]
  - [hasYaw, xsd:float, -1.40]

!Fluent
Class_Instance: [BBox, bBoxMug1_0]
StartTime: [0.0, 0.0]
FinishTime: [0.0, 0.0]
Properties:
  - [hasPose, Pose, poseBBMug1_0]
  - [hasXSize, xsd:float, 0.070]
  - [hasYSize, xsd:float, 0.094]
  - [hasZSize, xsd:float, 0.084]
---
!Fluent
Class_Instance: [Pose, poseBBMug1_0]
StartTime: [0.0, 0.0]
FinishTime: [0.0, 0.0]
Properties:
  - [hasX, xsd:float, 5.59]
  - [hasY, xsd:float, 10.29]
  - [hasZ, xsd:float, 0.75]
  - [hasYaw, xsd:float, 0.0]
