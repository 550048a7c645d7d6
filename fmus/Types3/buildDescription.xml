<?xml version="1.0" encoding="UTF-8"?>
<fmiBuildDescription fmiVersion="3.0">
  <BuildConfiguration modelIdentifier="Types3" description="FMI 3.0 co-simulation binary">
    <SourceFileSet language="C99">
      <SourceFile name="fmi3_cs.c"/>
      <SourceFile name="model.c"/>
    </SourceFileSet>
    <Library name="m"/>
  </BuildConfiguration>
</fmiBuildDescription>
