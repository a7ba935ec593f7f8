/*---------------------------------------------------------------------------*\
    Modified (granularInterFoam) 2026 pysilo developers
-------------------------------------------------------------------------------
License
    This file is part of OpenFOAM, distributed under the GNU General Public
    License, version 3 or later (see granularInterFoam.C).

Class
    Foam::faceFluxReconstruct

Description
    fvc::reconstruct of a face flux with the mesh's own part made once.

    fvc::reconstruct(ssf) is inv(surfaceSum(SfHat*Sf)) & surfaceSum(SfHat*ssf);
    its first factor depends on the mesh alone, yet fvc::reconstruct makes it
    (a tensor per face, their sums and a tensor inverse per cell) at every
    call: twice per pressure corrector in granularInterFoam, about a tenth of
    a step on the planar default mesh. Here it is made once and again only when the
    mesh changes; the result is the same to the last bit.

\*---------------------------------------------------------------------------*/

#ifndef faceFluxReconstruct_H
#define faceFluxReconstruct_H

#include "fvCFD.H"

namespace Foam
{

class faceFluxReconstruct
{
    const fvMesh& mesh_;

    //- Sf/|Sf| and inv(surfaceSum(SfHat*Sf)), for the mesh as it was made
    autoPtr<surfaceVectorField> SfHat_;
    autoPtr<volTensorField> inverse_;

    void makeGeometry()
    {
        SfHat_.reset(new surfaceVectorField(mesh_.Sf()/mesh_.magSf()));
        inverse_.reset
        (
            new volTensorField(inv(fvc::surfaceSum(SfHat_()*mesh_.Sf())))
        );
    }

public:

    explicit faceFluxReconstruct(const fvMesh& mesh)
    :
        mesh_(mesh)
    {}

    tmp<volVectorField> operator()(const surfaceScalarField& ssf)
    {
        if (!inverse_.valid() || mesh_.changing())
        {
            makeGeometry();
        }

        tmp<volVectorField> treconField
        (
            new volVectorField
            (
                IOobject
                (
                    "volIntegrate(" + ssf.name() + ')',
                    ssf.instance(),
                    mesh_,
                    IOobject::NO_READ,
                    IOobject::NO_WRITE
                ),
                inverse_() & fvc::surfaceSum(SfHat_()*ssf),
                extrapolatedCalculatedFvPatchField<vector>::typeName
            )
        );

        treconField.ref().correctBoundaryConditions();

        return treconField;
    }

    tmp<volVectorField> operator()(const tmp<surfaceScalarField>& tssf)
    {
        tmp<volVectorField> tvf(operator()(tssf()));
        tssf.clear();
        return tvf;
    }
};

} // End namespace Foam

#endif
